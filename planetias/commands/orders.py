"""``planetias orders SCENARIO``: the characteristic orders of the gear set (Table 2)."""

from __future__ import annotations

import argparse
from typing import Any

from .support import add_command, emit_json, load_from_args

__all__ = ["orders_report", "register"]

# (key of CharacteristicOrders, description, the paper's symbol)
ROWS = (
    ("carrier", "carrier rotation", "O_c"),
    ("sun", "sun rotation", "O_s"),
    ("sun_relative", "sun rotation relative to the carrier", "O_s - O_c"),
    ("planet_relative", "planet spin relative to the carrier", ""),
    ("planet_absolute", "planet spin (absolute)", ""),
    ("mesh", "meshing", "O_m"),
    ("sun_fault", "sun abnormal: tooth fault / eccentricity", "O_as"),
    ("planet_fault", "planet tooth fault (one flank)", ""),
    ("ring_fault", "ring tooth fault", ""),
)


def register(subparsers: Any) -> None:
    """Add the ``orders`` command."""
    add_command(
        subparsers,
        "orders",
        run,
        help="characteristic orders per carrier and per sun revolution (Table 2)",
        description="Characteristic orders of the scenario's gear set (Eqs. 15-17, Table 2), "
        "in events per carrier revolution (the encoder's reference) and per sun revolution.",
    )


def orders_report(scenario: Any) -> dict[str, Any]:
    """Orders of a scenario as plain data.

    Returns
    -------
    dict
        The orders per carrier revolution at the top level (keys as
        :data:`planetias.model.orders.ORDER_KEYS`), the same per sun revolution under
        ``"per_sun_revolution"``, exact fractions per carrier revolution under
        ``"exact_per_carrier_revolution"``, and the scenario and tooth counts.
    """
    from planetias.model.orders import characteristic_orders

    g = scenario.gearset
    orders = characteristic_orders(g.sun_teeth, g.planet_teeth, g.ring_teeth, g.planets)
    return {
        "scenario": scenario.name,
        "source": scenario.source,
        "gearset": {
            "sun_teeth": g.sun_teeth,
            "planet_teeth": g.planet_teeth,
            "ring_teeth": g.ring_teeth,
            "planets": g.planets,
        },
        "reference": "carrier",
        **orders.to_dict("carrier"),
        "per_sun_revolution": orders.to_dict("sun"),
        "exact_per_carrier_revolution": {k: str(v) for k, v in orders.exact().items()},
        "signed_speed_ratios": orders.speed_ratios,
    }


def _table(report: dict[str, Any]) -> str:
    g = report["gearset"]
    head = (
        f"Characteristic orders of {report['scenario']}: Zs = {g['sun_teeth']}, "
        f"Zp = {g['planet_teeth']}, Zr = {g['ring_teeth']}, N = {g['planets']}"
    )
    columns = ("item", "symbol", "carrier ref.", "sun ref.", "exact (carrier)")
    rows = [
        (
            label,
            symbol,
            f"{report[key]:.10g}",
            f"{report['per_sun_revolution'][key]:.10g}",
            report["exact_per_carrier_revolution"][key],
        )
        for key, label, symbol in ROWS
    ]
    widths = [max(len(str(r[i])) for r in (columns, *rows)) for i in range(len(columns))]

    def line(cells: tuple[str, ...]) -> str:
        left = [f"{c:<{w}}" for c, w in zip(cells[:2], widths[:2], strict=True)]
        right = [f"{c:>{w}}" for c, w in zip(cells[2:], widths[2:], strict=True)]
        return "  ".join(left + right).rstrip()

    rule = "  ".join("-" * w for w in widths)
    body = "\n".join(line(r) for r in rows)
    return (
        f"{head}\n(events per revolution of the reference shaft; the encoder is on the "
        f"carrier)\n\n{line(columns)}\n{rule}\n{body}"
    )


def run(args: argparse.Namespace) -> int:
    """Print the orders of ``args.scenario``."""
    report = orders_report(load_from_args(args))
    if args.json:
        emit_json(report)
    else:
        print(_table(report))
    return 0
