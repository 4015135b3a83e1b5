"""Scenario commands: ``scenario``/``check`` (validate and echo), ``keys``, ``list``."""

from __future__ import annotations

import argparse
from typing import Any

from .support import add_command, emit_json, format_mapping, load_from_args

__all__ = ["register", "scenario_report"]


def register(subparsers: Any) -> None:
    """Add the ``scenario`` (alias ``check``), ``keys`` and ``list`` commands."""
    add_command(
        subparsers,
        "scenario",
        run_scenario,
        aliases=("check",),
        help="validate a scenario and echo it in SI with its derived quantities",
        description="Validate SCENARIO (with any --set overrides) and print it resolved: "
        "the derived geometry (profile shifts, operating pressure angles, contact ratios), "
        "the shaft stiffnesses of Eq. 5, the kinematics and the excitation period, then "
        "every parameter in SI. Exit code 2 and one line on stderr if it is invalid.",
    )
    add_command(
        subparsers,
        "keys",
        run_keys,
        scenario=False,
        help="list every key a scenario file may have, with its unit and default",
    )
    add_command(
        subparsers,
        "list",
        run_list,
        scenario=False,
        help="list the shipped scenarios (usable by name, e.g. paper/sun_fault)",
    )


def scenario_report(scenario: Any) -> dict[str, Any]:
    """A scenario as plain data: identity, derived quantities, SI values, the document."""
    from planetias.scenarios.derived import derived_quantities, si_parameters

    return {
        "name": scenario.name,
        "description": scenario.description,
        "source": scenario.source,
        "overrides": list(scenario.overrides),
        "condition": scenario.condition_label,
        "derived": derived_quantities(scenario),
        "si": si_parameters(scenario),
        "document": scenario.document,
    }


def run_scenario(args: argparse.Namespace) -> int:
    """Validate and echo ``args.scenario``."""
    report = scenario_report(load_from_args(args))
    if args.json:
        emit_json(report)
        return 0
    overrides = "".join(f" --set {o}" for o in report["overrides"])
    print(f"{report['name']}: valid ({report['condition']}) from {report['source']}{overrides}")
    if report["description"]:
        print(report["description"])
    print("\n# derived quantities (SI)")
    print(format_mapping(report["derived"]))
    print("\n# parameters (SI)")
    print(format_mapping(report["si"]))
    return 0


def run_keys(args: argparse.Namespace) -> int:
    """Print the schema's keys."""
    from planetias.scenarios.schema import describe_keys

    rows = describe_keys()
    if args.json:
        emit_json(rows)
        return 0
    width = max(len(r["key"]) for r in rows)
    for r in rows:
        print(f"{r['key']:<{width}}  {r['expects']} [{r['unit']}], {r['need']}: {r['doc']}")
    return 0


def run_list(args: argparse.Namespace) -> int:
    """Print the shipped scenarios and their descriptions."""
    from planetias.scenarios.loader import shipped_scenarios
    from planetias.scenarios.yamlio import load_yaml_file

    entries = []
    for name, path in shipped_scenarios().items():
        document = load_yaml_file(path, name)
        text = document.get("description", "") if isinstance(document, dict) else ""
        entries.append({"name": name, "path": str(path), "description": text})
    if args.json:
        emit_json(entries)
        return 0
    width = max((len(e["name"]) for e in entries), default=0)
    for e in entries:
        print(f"{e['name']:<{width}}  {e['description']}")
    return 0
