from pathlib import Path

from artemis_sim.scene import Scene, generate_scene


def test_a_seed_gives_the_same_scene_and_another_seed_a_different_one() -> None:
    assert generate_scene(5, 10) == generate_scene(5, 10)
    assert generate_scene(5, 10) != generate_scene(6, 10)


def test_victims_lie_on_free_ground_inside_the_site() -> None:
    scene = generate_scene(11, 15, width_m=30, height_m=20, rubble=30)
    assert len(scene.victims) == 15
    for victim in scene.victims:
        assert 0 < victim.x_m < 30 and 0 < victim.y_m < 20
        assert not any(box.contains(victim.x_m, victim.y_m) for box in scene.rubble)


def test_scenes_are_files_that_reload_identically(tmp_path: Path) -> None:
    scene = generate_scene(3, 4)
    scene.save(tmp_path / "s.json")
    assert Scene.load(tmp_path / "s.json") == scene
