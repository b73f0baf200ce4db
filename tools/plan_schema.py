"""The JSON Schema check of an ``hcsp-plan/2`` document, shared by the Python tools
(tools/pybullet, tools/ros, tools/rerun).

The schema is docs/hcsp-plan-2.schema.json, generated from the Rust types (``refine schema``),
so a document these tools accept is one ``refine validate`` can read, field for field. Only
the ``jsonschema`` package is needed.
"""

import json
import os

import jsonschema

SCHEMA_PATH = os.path.normpath(
    os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs",
                 "hcsp-plan-2.schema.json"))

_validator = None


class SchemaError(Exception):
    """The document does not match the schema: the message names the field."""


def validator():
    """The schema's validator, built once."""
    global _validator
    if _validator is None:
        with open(SCHEMA_PATH, encoding="utf-8") as f:
            schema = json.load(f)
        cls = jsonschema.validators.validator_for(schema)
        cls.check_schema(schema)
        _validator = cls(schema)
    return _validator


def _field(path):
    """``actions[0].grasp`` rather than jsonschema's ``$.actions[0].grasp``."""
    return "document" if path == "$" else path[2:] if path.startswith("$.") else path


def _explain(error):
    """(field, message) of the error that says what is wrong. For "not valid under any of
    the given schemas" (a field that may be null, a shape that is one of four) it is the
    alternative's own error that went deepest into the value, a non-null alternative first;
    when every alternative is a constant (an action's kind), the constants."""
    while error.context:
        if all(e.validator == "const" for e in error.context):
            allowed = ", ".join(repr(e.validator_value) for e in error.context)
            return _field(error.json_path), f"{error.instance!r} is not one of {allowed}"
        keys = [alt.get("required", [None])[0] if isinstance(alt, dict) else None
                for alt in error.validator_value or []]
        if all(keys) and all(e.absolute_path == error.absolute_path for e in error.context):
            # A tagged union (a shape: {"box": {...}}) whose tag is wrong: name the tags.
            return _field(error.json_path), (f"expected one of {', '.join(map(repr, keys))} "
                                             f"as the only key, got {error.instance!r}")

        def rank(e):
            return (len(e.absolute_path), e.validator != "type" or e.validator_value != "null")
        error = max(error.context, key=rank)
    return _field(error.json_path), error.message


def check(doc, samples="ends"):
    """Raises ``SchemaError`` naming the field if ``doc`` (decoded JSON) is not a valid
    hcsp-plan/2 document.

    ``samples="ends"`` checks the dense samples' first and last entries only, ``"all"``
    every one. The schema check of all samples costs 38 s on a Fig. 1 document with
    ``--json-samples`` (17,500 samples; 0.05 s for everything else), so the tools check the
    ends against the schema and every sample's fields themselves.
    """
    if samples not in ("ends", "all"):
        raise ValueError(f"samples must be 'ends' or 'all', not {samples!r}")
    subject = doc
    if samples == "ends" and isinstance(doc, dict) and isinstance(doc.get("samples"), list) \
            and len(doc["samples"]) > 2:
        subject = dict(doc, samples=[doc["samples"][0], doc["samples"][-1]])
    error = jsonschema.exceptions.best_match(validator().iter_errors(subject))
    if error is None:
        return
    where, message = _explain(error)
    if subject is not doc and where.startswith("samples[1]"):
        where = f"samples[{len(doc['samples']) - 1}]" + where[len("samples[1]"):]
    message = message if len(message) <= 200 else message[:197] + "..."
    raise SchemaError(f"{where}: {message} (schema: docs/hcsp-plan-2.schema.json)")
