"""Robot agent settings, read from ARTEMIS_ROBOT_* environment variables (and .env)."""

import ipaddress
import math
from pathlib import Path
from typing import Literal, Self

from pydantic import Field, field_validator, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict

from artemis_shared.zenoh_session import ZenohSettings, given_fields

_ID = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"
# A searching robot names each person it finds f"{robot_id}-p{seq}" (mission/encounter.py), which
# must still be a contract Identifier (64 characters) when seq has its most digits (19: < 2**63).
# A longer robot id passed here and failed validation at the first person found, ending the mission.
ROBOT_ID_MAX_CHARS = 64 - len("-p") - len(str(2**63 - 1))
_ROBOT_ID = rf"^[A-Za-z0-9][A-Za-z0-9_.-]{{0,{ROBOT_ID_MAX_CHARS - 1}}}$"
HAND_PLACED_SD_M, HAND_POINTED_SD_RAD = 0.25, math.radians(5)  # a body set down at a marked spot


class RobotZenohSettings(ZenohSettings):
    """The robot's Zenoh defaults, as field defaults: the environment may set one field
    (``ARTEMIS_ROBOT_ZENOH__CONNECT``) and the others keep the robot's values. As a default *instance*
    they did not: setting CONNECT built a plain ``ZenohSettings`` with no listen endpoint.

    A peer also listens (any free port) so the hub can introduce robots to each other: peers that
    only connect never hear one another, and shared coverage and peers' finds then go nowhere.
    With a router (docker-compose: client mode) no robot needs to listen.
    """

    listen: list[str] = Field(default_factory=lambda: ["tcp/127.0.0.1:0"])
    connect: list[str] = Field(default_factory=lambda: ["tcp/127.0.0.1:7447"])


class RobotSettings(BaseSettings):
    model_config = SettingsConfigDict(
        env_prefix="ARTEMIS_ROBOT_", env_file=".env", env_nested_delimiter="__", extra="ignore"
    )

    robot_id: str = Field(default="robot-1", pattern=_ROBOT_ID)
    incident_id: str = Field(default="demo", pattern=_ID)
    state_dir: Path = Field(default=Path("var/robots"), description="outbox and seq counter live here")
    scene: Path | None = Field(default=None, description="scene JSON for the scripted mission")
    speed_m_s: float = Field(default=1.0, gt=0, description="scripted walking speed")
    time_scale: float = Field(default=1.0, gt=0, description=">1 runs the scripted mission faster")
    status_period_s: float = Field(default=1.0, gt=0)
    resend_after_s: float = Field(default=2.0, gt=0, description="first retry of an unacked message")
    resend_max_s: float = Field(default=30.0, gt=0, description="retry back-off cap")
    outbox_max_messages: int = Field(default=100_000, ge=100, description="bounds the outbox on disk")
    stop_flush_s: float = Field(
        default=3.0,
        ge=0,
        le=60,
        description="on stop, wait this long for the hub to acknowledge what is pending",
    )
    # The search mission (issue #6): search -> approach -> arrived -> next in the simulated world.
    mission: Literal["scripted", "search"] = Field(default="scripted", description="scripted or search")
    sim_endpoint: str = Field(default="tcp/127.0.0.1:7450", description="the world process's Zenoh endpoint")
    planner: Literal["fps", "sweep", "random"] = Field(default="fps")
    stop_fraction: float = Field(default=0.9, gt=0, le=1, description="search until this much is covered")
    # No camera frame this long: the robot stops, reports the camera lost, and waits for frames. It
    # drives blind until then; the world's camera runs at 15 Hz, so a second is already a fault.
    camera_timeout_s: float = Field(default=1.0, gt=0, description="no frame this long: stop and wait")
    return_battery_pct: float = Field(
        default=20.0,
        ge=0,
        le=100,
        description="below this charge the robot goes back to its start on its own",
    )
    return_when_done: bool = Field(default=True, description="go back to the start when the search is done")
    start_x_m: float = 1.0
    start_y_m: float = 1.0
    start_yaw_rad: float = Field(default=0.785, ge=-3.1416, le=3.1416)
    # How well the start is known, 1-sigma: every later position inherits it. None: exact in the
    # simulator; for a real body set down by hand and pointed by eye, HAND_PLACED_SD_M and _RAD.
    start_uncertainty_m: float | None = Field(
        default=None, ge=0, le=100, description="start position, 1-sigma"
    )
    start_heading_uncertainty_rad: float | None = Field(
        default=None, ge=0, le=3.1416, description="start heading, 1-sigma"
    )
    site_width_m: float | None = Field(default=None, gt=0, description="search area; default: the scene's")
    site_height_m: float | None = Field(default=None, gt=0)
    # The body: the MuJoCo world (`artemis-sim world`, over Zenoh at sim_endpoint) or a real Unitree
    # Go1 (unitree-legged-sdk high-level UDP to its controller, and an OpenCV camera). The go1_*
    # defaults are the SDK's: the controller at 192.168.123.161:8082, this computer on 8080.
    backend: Literal["sim", "go1"] = Field(default="sim", description="sim or go1")
    go1_ip: str = Field(default="192.168.123.161", description="the Go1 controller's IPv4 address")
    go1_port: int = Field(default=8082, ge=1, le=65535, description="the controller's high-level UDP port")
    go1_local_port: int = Field(default=8080, ge=0, le=65535, description="our UDP port; 0: any free")
    go1_camera: int | str = Field(default=0, description="OpenCV camera index, device path or URL")
    go1_camera_fov_rad: float = Field(default=1.74, gt=0, lt=3.1416, description="camera's horizontal FOV")
    go1_state_timeout_s: float = Field(default=0.5, gt=0, description="no state this long: controller silent")
    go1_start_timeout_s: float = Field(default=5.0, gt=0, description="wait this long at start for state")
    zenoh: RobotZenohSettings = Field(default_factory=RobotZenohSettings)
    _zenoh_given = field_validator("zenoh", mode="before")(given_fields)

    @field_validator("go1_ip")
    @classmethod
    def _an_ipv4_address(cls, value: str) -> str:
        # The SDK takes the address as it is: a name or a typo would only look like a silent robot.
        try:
            return str(ipaddress.IPv4Address(value))
        except ValueError:
            raise ValueError(f"{value!r} is not an IPv4 address (the Go1's is 192.168.123.161)") from None

    @field_validator("go1_camera", mode="before")
    @classmethod
    def _camera_index(cls, value: object) -> object:
        """``"0"`` (as the environment gives it) is camera index 0; anything else a path or URL."""
        if isinstance(value, str) and value.strip().isdigit():
            return int(value)
        if isinstance(value, str) and not value.strip():
            raise ValueError("empty: give a camera index (0), a device path or a URL")
        return value

    @model_validator(mode="after")
    def _a_whole_search_area(self) -> Self:
        if (self.site_width_m is None) != (self.site_height_m is None):
            raise ValueError(
                "site_width_m and site_height_m go together: give both (metres, from the start corner) "
                "or neither (the scene's extent)"
            )
        return self

    @model_validator(mode="after")
    def _a_body_for_the_mission(self) -> Self:
        if self.backend == "go1" and self.mission != "search":
            raise ValueError(
                "backend 'go1' needs mission 'search' (--mission search): the scripted mission replays "
                "a path and drives no body"
            )
        return self

    def start_sd(self) -> tuple[float, float]:
        """(position m, heading rad) 1-sigma of the start, as given or as the body's default."""
        by_hand = self.backend == "go1"
        position, heading = self.start_uncertainty_m, self.start_heading_uncertainty_rad
        if position is None:
            position = HAND_PLACED_SD_M if by_hand else 0.0
        if heading is None:
            heading = HAND_POINTED_SD_RAD if by_hand else 0.0
        return position, heading

    def outbox_path(self) -> Path:
        """One outbox per incident: with one per robot, the last incident's unacknowledged messages
        were resent for ever to a hub long gone, and a stop waited for their acknowledgement in vain.
        They stay in that incident's file, for the day its hub is back."""
        return self.state_dir / self.incident_id / f"{self.robot_id}.outbox.sqlite"
