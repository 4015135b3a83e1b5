"""classify_condition: the verdict on synthetic signals and on the simulated paper scenarios."""

from __future__ import annotations

import math

import numpy as np
import pytest

from planetias.diagnostics import LABELS, analyze_abnormal, classify_condition, pearson_kurtosis

SPR = 2500
ABNORMAL, MESH = 12.0, 84.0
N = 4 * SPR  # four revolutions: every order of interest, and every integer order, on a bin
THETA = 2 * np.pi * np.arange(N) / SPR


def _mesh() -> np.ndarray:
    return np.cos(MESH * THETA) + 0.3 * np.cos(2 * MESH * THETA + 0.4)


def _impulses(width: float = 0.004, amplitude: float = 0.2) -> np.ndarray:
    """Gaussian pulses once per abnormal period: a flat comb up to ~1 / width orders."""
    phase = (THETA * ABNORMAL / (2 * np.pi)) % 1.0
    distance = np.minimum(phase, 1 - phase) * 2 * np.pi / ABNORMAL  # [rad] to the next pulse
    return amplitude * np.exp(-0.5 * (distance / width) ** 2)


def _noise(scale: float, seed: int = 0) -> np.ndarray:
    return scale * np.random.default_rng(seed).standard_normal(N)


def _modulation() -> np.ndarray:
    return (1 + 0.1 * np.cos(ABNORMAL * THETA)) * _mesh() + 0.02 * np.cos(ABNORMAL * THETA)


def classify(x, **kwargs):
    return classify_condition(x, SPR, ABNORMAL, MESH, **kwargs)


def test_impulse_train_is_a_localized_fault():
    v = classify(_mesh() + _impulses() + _noise(1e-3))
    assert v.label == "localized fault"
    assert v.evidence["kurtosis_reconstructed"] > 10  # sharp pulses
    assert 0.5 < v.evidence["first_harmonic_excess"] < 2  # a flat comb
    assert "kurtosis" in v.reason and "> 4.5" in v.reason


def test_sinusoidal_modulation_is_eccentricity():
    v = classify(_modulation() + _noise(1e-3))
    assert v.label == "eccentricity"
    assert v.evidence["kurtosis_reconstructed"] < 4.5
    assert v.evidence["modulation_fraction"] > 0.99  # only 12, 72, 96, 156, 180, ...
    assert "smooth modulation" in v.reason and "by elimination" not in v.reason


def test_impulses_with_a_strong_first_harmonic_are_both():
    v = classify(_mesh() + _impulses() + 0.05 * np.cos(ABNORMAL * THETA) + _noise(1e-3))
    assert v.label == "both"
    assert v.evidence["impulsive"]
    assert v.evidence["first_harmonic_excess"] > 2
    assert "heuristic" in v.reason


@pytest.mark.parametrize(
    ("signal", "why"),
    [
        (_mesh(), "of the IAS fluctuation's rms"),  # only mesh harmonics: rounding residue
        (_mesh() + _noise(1e-2), "what the noise around them would"),
        (_noise(1.0), "what the noise around them would"),
    ],
)
def test_neither_is_healthy(signal, why):
    v = classify(signal)
    assert v.label == "healthy"
    assert why in v.reason
    assert not v.evidence["present"]


def test_noise_snr_is_about_one_for_pure_noise():
    snrs = [classify(_noise(1.0, seed)).evidence["snr"] for seed in range(5)]
    assert 0.8 < np.mean(snrs) < 1.2


def test_periodic_content_at_the_carrier_harmonics_masks_the_abnormal_lines():
    # a line-spacing-like error: random lines at every integer order, like the gear's
    rng = np.random.default_rng(1)
    orders = np.arange(1, 400)
    periodic = (0.01 * rng.rayleigh(size=orders.size))[:, None] * np.cos(
        orders[:, None] * THETA + rng.uniform(0, 2 * np.pi, orders.size)[:, None]
    )
    x = _mesh() + periodic.sum(axis=0)
    unmasked = classify(x)
    assert unmasked.label != "healthy"  # without the nuisance order it looks abnormal
    masked = classify(x, nuisance_order=1.0)
    assert masked.label == "healthy"
    assert 0.5 < masked.evidence["snr_nuisance"] < 2
    assert "periodic content at the neighbouring harmonics of order 1" in masked.reason
    # a fault well above that content still shows
    fault = classify(x + _impulses(amplitude=2.0), nuisance_order=1.0)
    assert fault.label == "localized fault"


def test_thresholds_are_parameters_and_reported():
    x = _mesh() + _impulses() + _noise(1e-3)
    v = classify(x, impulsive_kurtosis=100.0)
    assert v.label == "eccentricity"  # not impulsive enough any more
    assert v.evidence["thresholds"]["impulsive_kurtosis"] == 100.0
    assert classify(x, min_relative_rms=0.5).label == "healthy"
    assert classify(x, first_harmonic_excess=0.5).label == "both"
    assert set(LABELS) == {"healthy", "localized fault", "eccentricity", "both"}


def test_a_given_analysis_is_used_and_agrees():
    x = _modulation() + _noise(1e-3)
    analysis = analyze_abnormal(x, SPR, ABNORMAL, MESH)
    a = classify(x, analysis=analysis)
    b = classify(x)
    assert a.label == b.label
    assert a.evidence["kurtosis_reconstructed"] == pytest.approx(
        float(pearson_kurtosis(analysis.reconstruction.signal)), rel=1e-9
    )


def test_off_bin_record_is_classified_alike():
    x = _mesh() + _impulses() + _noise(1e-3)
    v = classify(x[: N - 333])  # 3.87 revolutions: orders off their bins
    assert v.label == "localized fault"


def test_non_modulation_smooth_content_is_eccentricity_by_elimination():
    rng = np.random.default_rng(2)
    ks = np.array([2, 3, 4, 5, 9, 10])  # abnormal harmonics an eccentricity does not make
    smooth = sum(0.01 * np.cos(k * ABNORMAL * THETA + rng.uniform(0, 6)) for k in ks)
    v = classify(_mesh() + smooth + _noise(1e-4))
    assert v.label == "eccentricity"
    assert "by elimination" in v.reason and v.evidence["modulation_fraction"] < 0.5


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"impulsive_kurtosis": 0.0}, "impulsive_kurtosis=0.0"),
        ({"min_snr": -1.0}, "min_snr=-1.0"),
        ({"comb_harmonics": 0}, "comb_harmonics=0"),
        ({"nuisance_order": -1.0}, "nuisance_order=-1.0"),
        ({"floor_exclude_orders": [0.0]}, r"floor_exclude_orders\[0\]=0.0"),
    ],
)
def test_bad_parameters_echo_the_value(kwargs, match):
    with pytest.raises(ValueError, match=match):
        classify(_mesh(), **kwargs)


def test_no_abnormal_harmonic_left_is_an_error():
    with pytest.raises(ValueError, match="nothing to reconstruct"):
        classify_condition(_mesh(), SPR, 84.0, 84.0)  # every abnormal harmonic is a mesh one


# -- the paper's four scenarios, simulated -----------------------------------------------------
PAPER = ("healthy", "sun_fault", "sun_eccentricity", "sun_fault_eccentricity")


@pytest.fixture(scope="module")
def paper_verdicts():
    from planetias.scenarios.loader import load_scenario
    from planetias.scenarios.reports.simulation_report import ias_analysis, simulate_scenario

    verdicts = {}
    for name in PAPER:
        scenario = load_scenario(f"paper/{name}", ["simulation.carrier_revolutions=2"])
        run = simulate_scenario(scenario, quiet=True, floquet=False)
        analysis = ias_analysis(run)
        verdicts[name] = (
            classify_condition(
                run.solution.carrier_ias_fluctuation,
                SPR,
                ABNORMAL,
                MESH,
                analysis=analysis,
                floor_exclude_orders=[4.0],
                nuisance_order=1.0,
            ),
            scenario.condition_label,
        )
    return verdicts


@pytest.mark.slow
def test_paper_healthy_fault_and_eccentricity_are_told_apart(paper_verdicts):
    for name in ("healthy", "sun_fault", "sun_eccentricity"):
        verdict, truth = paper_verdicts[name]
        assert verdict.label == truth, (name, verdict.reason)
    healthy = paper_verdicts["healthy"][0].evidence
    eccentric = paper_verdicts["sun_eccentricity"][0].evidence
    fault = paper_verdicts["sun_fault"][0].evidence
    # margins of the presence threshold (5e-4) on either side (module docstring)
    assert healthy["relative_rms"] < 5e-5 and eccentric["relative_rms"] > 2e-3
    # Table 3's pattern: jitters for the fault, none for the eccentricity
    assert fault["kurtosis_reconstructed"] > 7 and eccentric["kurtosis_reconstructed"] < 4
    assert eccentric["modulation_fraction"] > 0.95


@pytest.mark.slow
def test_fault_with_eccentricity_reads_as_a_localized_fault_as_the_paper_claims(paper_verdicts):
    """The paper's own outcome (Sections 5.2 and 6): with or without eccentricity a localized
    fault shows as jitters and a high reconstructed kurtosis, so the fault is what is found;
    its test rig's faulty gearbox is "a sun gear localized fault combined with eccentricity".
    Here too: the fault's comb with or without the eccentricity gives about the same
    first-harmonic ratio, far below the threshold that would add the eccentricity (module
    docstring), so the verdict does not say "both"."""
    both, truth = paper_verdicts["sun_fault_eccentricity"]
    assert truth == "both"
    assert both.label == "localized fault"
    fault = paper_verdicts["sun_fault"][0].evidence
    ratios = (fault["first_harmonic_excess"], both.evidence["first_harmonic_excess"])
    assert all(0.3 < r < 1.0 for r in ratios)
    assert math.isclose(*ratios, rel_tol=0.2)
