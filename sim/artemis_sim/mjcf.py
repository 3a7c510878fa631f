"""A scene file becomes a MuJoCo model: ground, boundary walls, rubble, victim figures, robots.

Robots are planar bases (slide x, slide y, hinge yaw) driven by velocity actuators, which is the
level of the Go1's high-level API. Each carries a forward camera (640x480), three ultrasonic-like
rays in a narrow cone, and an IMU site (gyro + accelerometer). Shadows are off: on this CPU they
triple the cost of a frame (stack-notes).
"""

import math
from dataclasses import dataclass

from artemis_sim.figures import ARM_LENGTH_M, arm_centre, figure_parts, texture_name, texture_png
from artemis_sim.scene import Box, Scene

CAMERA_WIDTH, CAMERA_HEIGHT = 640, 480
CAMERA_FOVY_DEG = 58.0
CAMERA_HEIGHT_M = 0.5  # above the ground, on the robot's head
CAMERA_PITCH_DEG = 6.0  # tilted up a little so a standing adult's face stays in view near by
RANGE_MAX_M = 4.0  # ultrasonic-like reach
RANGE_CONE_DEG = 10.0  # the side rays of the cone
BODY_HALF = (0.32, 0.15, 0.1)
BODY_Z = 0.25
WALL_HEIGHT_M = 2.0
TIMESTEP_S = 0.005

_COLOURS = {"cloth": "0.18 0.22 0.35 1", "rubble": "0.45 0.42 0.38 1", "wall": "0.55 0.52 0.48 1"}


@dataclass(frozen=True)
class RobotStart:
    robot_id: str
    x_m: float
    y_m: float
    yaw_rad: float = 0.0


def horizontal_fov_rad() -> float:
    half_v = math.radians(CAMERA_FOVY_DEG) / 2
    return 2 * math.atan(math.tan(half_v) * CAMERA_WIDTH / CAMERA_HEIGHT)


def _fmt(*values: float) -> str:
    return " ".join(f"{v:.4f}" for v in values)


def _assets(scene: Scene) -> tuple[str, dict[str, bytes]]:
    names = sorted({texture_name(v) for v in scene.victims})
    files = {f"{n}.png": texture_png(n.removesuffix("_lying"), n.endswith("_lying")) for n in names}
    xml = [
        '<texture name="sky" type="skybox" builtin="gradient" rgb1=".62 .7 .8" rgb2=".25 .27 .3" '
        'width="256" height="256"/>',
        '<texture name="ground" type="2d" builtin="checker" rgb1=".42 .39 .34" rgb2=".36 .34 .31" '
        'width="256" height="256"/>',
        '<material name="ground" texture="ground" texrepeat="40 40"/>',
    ]
    for n in names:
        xml.append(f'<texture name="{n}" type="2d" file="{n}.png"/>')
        xml.append(f'<material name="{n}" texture="{n}" texrepeat="1 1" texuniform="false"/>')
    return "\n".join(xml), files


def _box_geom(name: str, box: Box, height: float, rgba: str) -> str:
    cx, cy = (box.x_min_m + box.x_max_m) / 2, (box.y_min_m + box.y_max_m) / 2
    hx, hy = (box.x_max_m - box.x_min_m) / 2, (box.y_max_m - box.y_min_m) / 2
    return (
        f'<geom name="{name}" type="box" pos="{_fmt(cx, cy, height / 2)}" '
        f'size="{_fmt(hx, hy, height / 2)}" rgba="{rgba}"/>'
    )


def _rubble(scene: Scene) -> str:
    geoms = []
    for i, box in enumerate(scene.rubble):
        height = 0.5 + (i * 0.37) % 1.5  # varied but reproducible heights, 0.5-2.0 m
        geoms.append(_box_geom(f"rubble_{i}", box, height, _COLOURS["rubble"]))
    w, h, t = scene.width_m, scene.height_m, 0.2
    walls = [
        Box(x_min_m=-t, y_min_m=-t, x_max_m=w + t, y_max_m=0),
        Box(x_min_m=-t, y_min_m=h, x_max_m=w + t, y_max_m=h + t),
        Box(x_min_m=-t, y_min_m=0, x_max_m=0, y_max_m=h),
        Box(x_min_m=w, y_min_m=0, x_max_m=w + t, y_max_m=h),
    ]
    geoms += [_box_geom(f"wall_{i}", b, WALL_HEIGHT_M, _COLOURS["wall"]) for i, b in enumerate(walls)]
    return "\n".join(geoms)


def _victims(scene: Scene) -> str:
    bodies = []
    for v in scene.victims:
        geoms = []
        for part in figure_parts(v):
            look = (
                f'material="{texture_name(v)}"' if part.material == "photo" else f'rgba="{_COLOURS["cloth"]}"'
            )
            geoms.append(
                f'<geom name="victim_{v.victim_id}_{part.name}" type="box" pos="{_fmt(*part.centre)}" '
                f'size="{_fmt(*part.half)}" {look}/>'
            )
        arm = arm_centre(v, raised=False)
        geoms.append(
            f'<geom name="victim_{v.victim_id}_arm" type="box" pos="{_fmt(*arm)}" '
            f'size="{_fmt(0.04, 0.05 * v.scale, ARM_LENGTH_M * v.scale / 2)}" '
            f'rgba="{_COLOURS["cloth"]}" contype="0" conaffinity="0"/>'
        )
        bodies.append(
            f'<body name="victim_{v.victim_id}" pos="{_fmt(v.x_m, v.y_m, 0)}" '
            f'euler="0 0 {math.degrees(v.facing_rad):.3f}">\n' + "\n".join(geoms) + "\n</body>"
        )
    return "\n".join(bodies)


def _robot(start: RobotStart) -> str:
    rid = start.robot_id
    pitch = math.radians(CAMERA_PITCH_DEG)
    cam_z = CAMERA_HEIGHT_M - BODY_Z
    cone = math.radians(RANGE_CONE_DEG)
    rays = []
    for k, angle in enumerate((0.0, cone, -cone)):
        rays.append(
            f'<site name="{rid}_range{k}" pos="{_fmt(BODY_HALF[0] + 0.01, 0, 0)}" '
            f'zaxis="{_fmt(math.cos(angle), math.sin(angle), 0)}" size="0.01"/>'
        )
    return f"""
<body name="{rid}" pos="{_fmt(start.x_m, start.y_m, BODY_Z)}">
  <joint name="{rid}_x" type="slide" axis="1 0 0" damping="0"/>
  <joint name="{rid}_y" type="slide" axis="0 1 0" damping="0"/>
  <joint name="{rid}_yaw" type="hinge" axis="0 0 1" damping="0" ref="0"/>
  <geom name="{rid}_body" type="box" size="{_fmt(*BODY_HALF)}" mass="12" rgba=".15 .15 .17 1"/>
  <geom name="{rid}_head" type="box" pos="{_fmt(BODY_HALF[0] - 0.05, 0, cam_z - 0.03)}"
        size="0.05 0.06 0.05" mass="0.5" rgba=".1 .1 .1 1" contype="0" conaffinity="0"/>
  <camera name="{rid}_camera" pos="{_fmt(BODY_HALF[0] + 0.02, 0, cam_z)}"
          xyaxes="{_fmt(0, -1, 0, -math.sin(pitch), 0, math.cos(pitch))}" fovy="{CAMERA_FOVY_DEG}"/>
  <site name="{rid}_imu" pos="0 0 0" size="0.01"/>
  {"".join(rays)}
</body>"""


def _robot_hardware(start: RobotStart) -> tuple[str, str]:
    rid = start.robot_id
    actuators = (
        f'<velocity name="{rid}_vx" joint="{rid}_x" kv="400" ctrlrange="-3 3"/>'
        f'<velocity name="{rid}_vy" joint="{rid}_y" kv="400" ctrlrange="-3 3"/>'
        f'<velocity name="{rid}_wz" joint="{rid}_yaw" kv="30" ctrlrange="-4 4"/>'
    )
    sensors = (
        f'<gyro name="{rid}_gyro" site="{rid}_imu"/>'
        f'<accelerometer name="{rid}_accel" site="{rid}_imu"/>'
        + "".join(
            f'<rangefinder name="{rid}_range{k}" site="{rid}_range{k}" cutoff="{RANGE_MAX_M}"/>'
            for k in range(3)
        )
    )
    return actuators, sensors


def build_mjcf(scene: Scene, robots: list[RobotStart]) -> tuple[str, dict[str, bytes]]:
    """The MJCF text and the texture files it names (for MjModel.from_xml_string(xml, assets))."""
    if not robots:
        raise ValueError("robots: at least one robot is needed")
    if len({r.robot_id for r in robots}) != len(robots):
        raise ValueError("robots: robot ids must be unique")
    assets, files = _assets(scene)
    hardware = [_robot_hardware(r) for r in robots]
    xml = f"""<mujoco model="{scene.name}">
<option timestep="{TIMESTEP_S}" integrator="implicitfast"/>
<visual>
  <quality shadowsize="0"/>
  <global offwidth="{CAMERA_WIDTH}" offheight="{CAMERA_HEIGHT}"/>
  <headlight ambient=".35 .35 .35" diffuse=".4 .4 .4" specular="0 0 0"/>
  <rgba rangefinder="0 0 0 0"/>
</visual>
<asset>{assets}</asset>
<worldbody>
<light directional="true" pos="0 0 20" dir="0.3 0.2 -1" castshadow="false" diffuse=".6 .6 .6"/>
<geom name="ground" type="plane" size="{_fmt(scene.width_m, scene.height_m, 0.1)}"
      pos="{_fmt(scene.width_m / 2, scene.height_m / 2, 0)}" material="ground" contype="0" conaffinity="0"/>
{_rubble(scene)}
{_victims(scene)}
{"".join(_robot(r) for r in robots)}
</worldbody>
<actuator>{"".join(a for a, _ in hardware)}</actuator>
<sensor>{"".join(s for _, s in hardware)}</sensor>
</mujoco>"""
    return xml, files
