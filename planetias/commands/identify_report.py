"""What ``planetias identify`` says and writes: the text report, and the documents of a refused
recording or an unconverged fit."""

from __future__ import annotations

from .support import CommandFailed, emit_json, jsonable

__all__ = ["say_identification", "write_not_converged", "write_refusal"]


def say_identification(doc: dict) -> None:
    """The identification in plain text on stdout."""

    def fmt(entry):
        if entry["value"] is None:
            return f"— ({entry['note']})"
        text = f"{entry['value']:.6g}"
        if isinstance(entry["std"], float):
            text += f" ± {entry['std']:.3g}"
        if entry["ci95"]:
            lo, hi = entry["ci95"]
            text += f"  95 % [{lo:.6g}, {hi:.6g}]"
        return text

    adequacy = doc.get("adequacy") or {}
    where = doc.get("fault_location")
    if doc.get("fit_verdict") is not None:
        print(
            f"verdict: localized fault on the {where} (named by the location chains: "
            f"{doc['fault_location_reason']})"
        )
        print(
            f"  the fit, which holds a sun tooth fault and an eccentricity only, read "
            f"{doc['fit_verdict']}; its numbers below are not estimates of this fault"
        )
        if doc.get("fault_planet_note"):
            print(f"  {doc['fault_planet_note']}")
    elif doc["verdict"] == "inconclusive":
        print(f"verdict: inconclusive ({adequacy.get('message', '')})")
        print(f"best-fitting candidate: {doc['best_candidate']} (last iterate, not estimates)")
    else:
        print(f"verdict: {doc['verdict']} ({doc['criterion'].upper()})")
        if adequacy:
            print(
                f"  residual {adequacy['residual_over_noise']:.3g} times the noise (adequate "
                f"up to {adequacy['threshold']:g})"
            )
    baseline = doc.get("baseline")
    if baseline:
        print(
            f"  against the baseline {baseline['report']} (tuned from "
            f"{', '.join(baseline['recordings']) or 'its recordings'}; its uncertainty is in "
            "the intervals)"
        )
    if where is not None and doc.get("fit_verdict") is None:
        print(f"fault location: {where}")
    for e in doc["evidence"]:
        if e["candidate"] != doc["best_candidate"]:
            print(f"  against {e['candidate']}: ΔBIC {e['delta_bic']:.4g} ({e['strength']})")
    print(f"tooth stiffness loss: {fmt(doc['tooth_stiffness_loss'])}")
    if "eccentricity_offset_um" in doc:
        print(f"sun offset [um]: {fmt(doc['eccentricity_offset_um'])} (transmission error)")
    else:
        print(f"eccentricity depth: {fmt(doc['eccentricity_depth'])} (Eq. 14's modulation)")
    phase = doc["eccentricity_phase_deg"]
    print(f"eccentricity phase [deg]: {fmt(phase)}")
    if phase["value"] is not None:
        print(f"  {phase['note']}")
    tooth = doc["fault_tooth_detail"]
    value = "—" if tooth["value"] is None else int(tooth["value"])
    print(f"fault tooth: {value} ({tooth['note']})")
    from planetias.estimation.unknowns import NUISANCE_UNKNOWNS

    for name in NUISANCE_UNKNOWNS:
        if name in doc:
            print(f"{name.replace('_', ' ')}: {fmt(doc[name])} [{doc[name]['unit']}]")
    print(
        f"residual rms {doc['residual_rms']:.4g} rad/s (noise {doc['noise_rms']:.4g}), "
        f"{doc['iterations']} iterations, {doc['seconds']:.1f} s"
    )


def write_refusal(args, error, data, identifier_lines) -> None:
    """JSON and figures of a refused recording."""
    quality = error.quality
    doc = {"identified": False, "reason": str(error), "recording": jsonable(quality)}
    if getattr(error, "check", None) is not None:
        doc["gear_orders_check"] = jsonable(error.check)
    if args.json:
        emit_json(doc)
    if args.out:
        from planetias.infrastructure.atomic import atomic_output_dir
        from planetias.scenarios.reports.figure_io import save_figure
        from planetias.scenarios.reports.identify_figures import quality_figure

        average = None
        if quality is not None and data.size >= identifier_lines:
            average = data.periodic_average(identifier_lines).mean
        with atomic_output_dir(args.out) as out:
            out.write_json("identification.json", doc)
            if quality is not None:
                figure = quality_figure(quality, average, data.ppr)
                save_figure(figure, out.path("quality.png"))


def write_not_converged(args, error) -> None:
    """Write what the unconverged fit reached, then fail (exit 1)."""
    doc = {
        "identified": False,
        "converged": False,
        "reason": str(error),
        "candidate": error.fit.candidate,
        "last_iterate": error.fit.last_iterate(),
        "message": error.fit.message,
    }
    if args.json:
        emit_json(doc)
    if args.out:
        from planetias.infrastructure.atomic import atomic_output_dir

        with atomic_output_dir(args.out) as out:
            out.write_json("identification.json", doc)
    raise CommandFailed(
        f"{error} (last iterate of the {error.fit.candidate} fit, not an estimate: "
        f"{error.fit.last_iterate()})"
    ) from None
