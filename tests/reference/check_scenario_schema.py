#!/usr/bin/env python3
"""Validates scenario files against the scenario file's JSON Schema, as an editor with Taplo
would: each TOML file read as JSON data and checked by an independent JSON Schema validator
(python-jsonschema, draft 2020-12). Exits 1 naming every error.

    python3 tests/reference/check_scenario_schema.py SCHEMA.json SCENARIO.toml [MORE.toml ...]
"""
import json
import sys
import tomllib

from jsonschema import Draft202012Validator


def main(schema_path, scenarios):
    with open(schema_path, encoding="utf-8") as f:
        schema = json.load(f)
    Draft202012Validator.check_schema(schema)
    validator = Draft202012Validator(schema)
    failed = 0
    for path in scenarios:
        with open(path, "rb") as f:
            data = tomllib.load(f)
        errors = sorted(validator.iter_errors(data), key=lambda e: list(e.path))
        for e in errors:
            key = ".".join(str(p) for p in e.path) or "(top level)"
            print(f"{path}: {key}: {e.message}")
        failed += bool(errors)
    print(f"{len(scenarios) - failed} of {len(scenarios)} scenarios valid")
    return 1 if failed else 0


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2:]))
