"""The batch route's fast JSON path: a body straight to ``Batch`` columns, answers straight to bytes.

Validating a 1,000-item batch through the pydantic contract builds 1,000 ``TriageRequest`` objects
and runs the cross-field check in Python for each (about 3.5 ms); msgspec decodes the same body
into plain structs, with the same types and ranges checked in C, in about 0.5 ms.

The decoder is *derived* from the contract's own JSON schema (``TriageBatchRequest``), never
written by hand, and it only ever accepts a subset of what the contract accepts, with the same
values: numbers as JSON numbers, enum values exactly, booleans as ``true``/``false``. Whatever it
does not accept — a string "72" pydantic's lax mode would take, an impossible value, a missing
field, a row with no usable field or diastolic above systolic — it hands back as ``None``, and the
route then validates the body through the contract, so every refusal (422 and its wording, 413) is
the contract's own. A schema shape this module does not know raises at import: the fast path must
change with the contract, not drift from it.
"""

from collections.abc import Mapping, Sequence
from operator import attrgetter
from typing import Annotated, Any, Final, Literal

import msgspec
import numpy as np

from artemis_shared.triage import TriageBatchRequest
from artemis_triage.columns import NUMBER_FIELDS, TEXT_FIELDS, Batch, float_matrix

Schema = Mapping[str, Any]


class UnsupportedSchemaError(TypeError):
    """The contract uses a JSON-schema shape the fast decoder cannot mirror exactly."""


def _resolve(schema: Schema, definitions: Schema) -> Schema:
    ref = schema.get("$ref")
    return definitions[ref.rsplit("/", 1)[-1]] if isinstance(ref, str) else schema


def _constraints(schema: Schema, meta_of: Mapping[str, str]) -> dict[str, Any]:
    """msgspec.Meta keywords for the JSON-schema constraints in ``meta_of`` (JSON key -> Meta
    keyword); any other constraint is one the fast path would not check, hence an error."""
    unknown = set(schema) - {"type", "title", "description", *meta_of}
    if unknown:
        raise UnsupportedSchemaError(f"schema keys {sorted(unknown)} in {schema}")
    return {meta: schema[key] for key, meta in meta_of.items() if key in schema}


def _scalar(schema: Schema) -> Any:
    """The msgspec type that accepts exactly these JSON values (a subset, for numbers)."""
    kind = schema.get("type")
    if "enum" in schema and kind == "string":
        return Literal[tuple(schema["enum"])]
    if kind in ("number", "integer"):
        python = float if kind == "number" else int
        return Annotated[python, msgspec.Meta(**_constraints(schema, {"minimum": "ge", "maximum": "le"}))]
    if kind == "string":
        return Annotated[str, msgspec.Meta(**_constraints(schema, {"maxLength": "max_length"}))]
    if kind == "boolean":
        _constraints(schema, {})
        return bool
    raise UnsupportedSchemaError(f"no fast decoder for {schema}")


def _optional(schema: Schema, definitions: Schema) -> Any:
    options = [_resolve(option, definitions) for option in schema.get("anyOf", [schema])]
    kinds = [option for option in options if option.get("type") != "null"]
    if len(kinds) != 1 or len(options) != 2 or schema.get("default", ...) is not None:
        raise UnsupportedSchemaError(f"a field that is not 'one type or null, default null': {schema}")
    return _scalar(kinds[0]) | None


def _item_struct(definitions: Schema) -> type[msgspec.Struct]:
    item = definitions["TriageRequest"]
    if item.get("required") or item.get("additionalProperties") is not False:
        raise UnsupportedSchemaError("TriageRequest: required fields or extra fields allowed")
    fields = [(name, _optional(schema, definitions), None) for name, schema in item["properties"].items()]
    if {name for name, _, _ in fields} != {*NUMBER_FIELDS, *TEXT_FIELDS}:
        raise UnsupportedSchemaError("TriageRequest's fields are not columns.NUMBER_FIELDS + TEXT_FIELDS")
    return msgspec.defstruct("TriageItem", fields, forbid_unknown_fields=True)


def _batch_struct() -> type[msgspec.Struct]:
    schema = TriageBatchRequest.model_json_schema()
    definitions = schema["$defs"]
    items = schema["properties"]["items"]
    if schema.get("required") != ["items"] or set(schema["properties"]) != {"items"}:
        raise UnsupportedSchemaError("TriageBatchRequest: expected exactly one required field, items")
    lengths = msgspec.Meta(min_length=items["minItems"], max_length=items["maxItems"])
    item: Any = _item_struct(definitions)  # a class made at run time: Any, for the type below
    return msgspec.defstruct(
        "TriageBatch", [("items", Annotated[list[item], lengths])], forbid_unknown_fields=True
    )


DECODER: Final = msgspec.json.Decoder(_batch_struct())
_NUMBERS, _TEXTS = attrgetter(*NUMBER_FIELDS), {name: attrgetter(name) for name in TEXT_FIELDS}


def _columns(items: Sequence[Any]) -> Batch:
    matrix = float_matrix(map(_NUMBERS, items), len(items), len(NUMBER_FIELDS))
    sex, mental, complaint = (list(map(_TEXTS[name], items)) for name in TEXT_FIELDS)
    return Batch(len(items), dict(zip(NUMBER_FIELDS, matrix.T, strict=True)), sex, mental, complaint)


def _consistent(batch: Batch) -> bool:
    """``TriageRequest``'s cross-field checks, on whole columns: every row has a usable field, and
    no diastolic pressure is above the systolic one (NaN compares False: a missing one passes)."""
    no_number = np.isnan(np.column_stack(list(batch.numbers.values()))).all(axis=1)
    texts = (batch.sex, batch.mental_status, batch.chief_complaint)
    if any(all(column[row] is None for column in texts) for row in np.flatnonzero(no_number).tolist()):
        return False
    return not bool((batch.numbers["diastolic_bp_mmhg"] > batch.numbers["systolic_bp_mmhg"]).any())


def decode_batch(body: bytes) -> Batch | None:
    """The body's rows as columns, or None when the contract must judge it (see the module doc)."""
    try:
        batch = _columns(DECODER.decode(body).items)  # type: ignore[attr-defined]
    except msgspec.DecodeError:  # ValidationError is one: malformed JSON, wrong type, out of range
        return None
    return batch if _consistent(batch) else None


ENCODER: Final = msgspec.json.Encoder()


def encode(answer: Any) -> bytes:
    """An answer (``service.Answer`` / ``BatchAnswer``) as JSON: the bytes pydantic would write."""
    return ENCODER.encode(answer)
