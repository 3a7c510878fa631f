"""Token checks. Tokens come only from configuration; there is no default token, ever."""

import hmac
import re

from artemis_hub.auth.models import Principal, Role

# Obvious placeholders people paste from examples: refused even if long enough.
_PLACEHOLDERS = {"changeme", "change-me", "secret", "token", "password", "example", "test", "admin"}
MIN_TOKEN_LENGTH = 16
MIN_DISTINCT_CHARACTERS = 6  # 16 random hex digits have fewer in about 3 of 100,000 tokens
_ONLY_PLACEHOLDERS = re.compile("(?:" + "|".join(sorted(map(re.escape, _PLACEHOLDERS))) + ")+")
MAX_NAME_LENGTH = 100  # names are kept as the actor of every action and audit entry (100 characters)
HUB_ACTOR = "hub"  # the actor of the hub's own merges, which only the hub undoes by itself


def parse_tokens(spec: str) -> dict[str, Principal]:
    """Parse 'role:name:token' entries separated by commas or newlines; ValueError on anything weak."""
    tokens: dict[str, Principal] = {}
    for entry in (e.strip() for e in spec.replace("\n", ",").split(",")):
        if not entry:
            continue
        role, name, token = _split(entry)
        if token in tokens:
            raise ValueError(f"token of {name!r} is used twice")
        tokens[token] = Principal(name=name, role=role)
    if not tokens:
        raise ValueError("no tokens configured: set ARTEMIS_TOKENS='role:name:token,…' (no defaults exist)")
    return tokens


def _split(entry: str) -> tuple[Role, str, str]:
    parts = entry.split(":", 2)
    if len(parts) != 3:
        raise ValueError("each token entry must be role:name:token")
    role_text, name, token = parts
    try:
        role = Role(role_text)
    except ValueError:
        raise ValueError(
            f"unknown role {role_text!r}: use one of {', '.join(r.value for r in Role)}"
        ) from None
    if name == HUB_ACTOR:
        raise ValueError(f"the name {HUB_ACTOR!r} is the hub's own (its automatic merges): choose another")
    if not 1 <= len(name) <= MAX_NAME_LENGTH:
        raise ValueError(f"the name in {role_text}:{name[:20]}… must be 1 to {MAX_NAME_LENGTH} characters")
    if _weak(token):
        raise ValueError(f"token of {name!r} is too weak: at least {MIN_TOKEN_LENGTH} random characters")
    return role, name, token


def _weak(token: str) -> bool:
    """Short, nearly one character repeated, or placeholder words padded to length
    ("changemechangeme", "password12345678"): each placeholder is under 16 characters, so
    length alone let them through once repeated or numbered."""
    letters = re.sub(r"[^a-z]", "", token.lower())
    return (
        len(token) < MIN_TOKEN_LENGTH
        or len(set(token)) < MIN_DISTINCT_CHARACTERS
        or (bool(letters) and _ONLY_PLACEHOLDERS.fullmatch(letters) is not None)
    )


def identify(tokens: dict[str, Principal], presented: str | None) -> Principal | None:
    """Constant-time comparison against every configured token."""
    if not presented:
        return None
    match = None
    for token, principal in tokens.items():
        if hmac.compare_digest(token.encode(), presented.encode()):
            match = principal
    return match
