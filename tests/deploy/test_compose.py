"""docker-compose.yml: valid against the Compose Specification's JSON schema (no Docker engine runs
here), every build and mount points at a real path, secrets have no defaults, serving images no torch."""

import re
import tomllib
from pathlib import Path
from typing import Any

import jsonschema
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / ".cache" / "compose-spec" / "compose_spec.json"  # fetched by scripts/setup.sh
SECRETS = {"POSTGRES_PASSWORD", "ARTEMIS_TOKENS", "ARTEMIS_INCIDENT_ID"}
SERVING = {"hub", "triage-api", "web-ui"}
_VARIABLE = re.compile(r"\$\{(?P<name>[A-Z0-9_]+)(?:(?P<op>:[-?])(?P<arg>[^}]*))?\}")


def interpolate(text: str, env: dict[str, str]) -> str:
    """Compose's ${VAR}, ${VAR:-default} and ${VAR:?error} substitution."""

    def replace(match: re.Match[str]) -> str:
        name, op, arg = match["name"], match["op"], match["arg"]
        if env.get(name):
            return env[name]
        if op == ":?":
            raise ValueError(f"{name}: {arg}")
        return arg if op == ":-" else ""

    return _VARIABLE.sub(replace, text)


def _compose(env: dict[str, str]) -> dict[str, Any]:
    loaded: dict[str, Any] = yaml.safe_load(interpolate((ROOT / "docker-compose.yml").read_text(), env))
    return loaded


def _example_env() -> dict[str, str]:
    keys = [
        line.split("=", 1)[0]
        for line in (ROOT / ".env.example").read_text().splitlines()
        if "=" in line and not line.startswith("#")
    ]
    return dict.fromkeys(keys, "x" * 20)


def test_compose_file_is_valid_against_the_compose_specification() -> None:
    schema = yaml.safe_load(SCHEMA.read_text())
    jsonschema.Draft201909Validator(schema).validate(_compose(_example_env()))


def test_every_secret_is_required_and_listed_in_the_example() -> None:
    assert _example_env().keys() >= SECRETS
    for name in SECRETS:
        env = _example_env() | {name: ""}
        with pytest.raises(ValueError, match=name):
            _compose(env)
    assert all(
        not value
        for value in (
            line.split("=", 1)[1]
            for line in (ROOT / ".env.example").read_text().splitlines()
            if "=" in line and not line.startswith("#")
        )
    )


def test_builds_and_mounts_point_at_files_in_the_repository() -> None:
    services = _compose(_example_env())["services"]
    for name, service in services.items():
        build = service.get("build")
        if build:
            assert (ROOT / build["context"] / build["dockerfile"]).is_file(), name
        for volume in service.get("volumes", []):
            source = volume.split(":")[0]
            if source.startswith("."):
                assert (ROOT / source).exists(), f"{name}: {source}"


def _extras_installed(dockerfile: Path) -> set[str]:
    found = re.findall(r'pip install "?\.\[([a-z,]+)\]', dockerfile.read_text())
    return {extra for group in found for extra in group.split(",")}


def test_serving_images_carry_no_torch() -> None:
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    services = _compose(_example_env())["services"]
    for name in SERVING:
        build = services[name].get("build")
        if build is None:
            continue  # a stock image (nginx) serving static files
        installed = _extras_installed(ROOT / build["context"] / build["dockerfile"])
        assert installed, f"{name} installs no extra?"
        for extra in installed:
            assert not any(dep.startswith("torch") for dep in extras[extra]), (
                f"{name} pulls torch via [{extra}]"
            )


def test_health_checks_on_every_long_running_serving_service() -> None:
    services = _compose(_example_env())["services"]
    for name in (*SERVING, "postgres"):
        assert "healthcheck" in services[name], name


def test_the_schema_check_catches_a_broken_file() -> None:
    schema = yaml.safe_load(SCHEMA.read_text())
    broken = _compose(_example_env())
    broken["services"]["hub"]["restart_policy"] = "always"  # not a Compose key
    with pytest.raises(jsonschema.ValidationError, match="restart_policy"):
        jsonschema.Draft201909Validator(schema).validate(broken)
