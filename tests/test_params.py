"""Params: docs/MODEL.md section 10 defaults, round trips, replace, TOML files, closed forms."""

from __future__ import annotations

import copy
import math
import pickle
try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11: the backport (tomli, in the test extra)
    import tomli as tomllib
from pathlib import Path

import numpy as np
import pytest

import quadgait as qg

# docs/MODEL.md section 10, typed from the spec (not from the code).
SPEC_DEFAULTS = {
    "dt": 0.001,
    "body": {"mass": 500.0, "inertia": 130.0, "hip_offset": [0.6, 0.6, -0.6, -0.6], "gravity": 9.81},
    "control": {"height": 1.2, "pitch": math.pi / 2, "b_x": 500.0, "k_y": 5.0e4, "b_y": 7.0e3,
                "k_psi": 1.3e4, "b_psi": 1820.0, "ankle_torque": True,
                "distribution": "min_norm", "min_vertical_force": 0.0},
    "cpg": {"swing_time": 0.35, "coupling_gain": 5.0, "k_d": 3.0, "beta0": 0.375, "d_kick": 0.1,
            "swing_lag": 0.01, "swing_length_ratio": 0.9, "diagonal_coupling": False},
    "energy": {"viscosity": 60.0, "basal": 1500.0},
    "switching": {"ratio": 1.2, "dwell_cycles": 1.0, "enabled": True, "speed_source": "measured"},
    "gaits": [{"name": "walk", "beta": 0.75}, {"name": "trot", "beta": 0.5},
              {"name": "gallop", "beta": 0.25}],
}


def test_defaults_are_those_of_spec_section_10() -> None:
    p = qg.Params()
    assert p.to_dict() == SPEC_DEFAULTS
    assert p.dt == 0.001
    assert p.body.mass == 500.0 and p.body.hip_offset == (0.6, 0.6, -0.6, -0.6)
    assert p.control.pitch == math.pi / 2
    assert p.cpg.beta0 == 0.375
    assert p.switching.speed_source == "measured"
    assert [(g.name, g.beta) for g in p.gaits] == [("walk", 0.75), ("trot", 0.5), ("gallop", 0.25)]
    assert p.gait_names == ["walk", "trot", "gallop"]


def test_attribute_docstrings_give_units() -> None:
    assert "kg" in qg.Body.mass.__doc__
    assert "m/s^2" in qg.Body.gravity.__doc__
    assert "N/m" in qg.Control.k_y.__doc__
    assert "rad/s" in qg.Cpg.coupling_gain.__doc__
    assert "T_sw, s," in qg.Cpg.swing_time.__doc__
    assert "J/s" in qg.Energy.basal.__doc__
    assert qg.Params.dt.__doc__ and " s." in qg.Params.dt.__doc__


def test_round_trip_params_dict_toml_and_back(tmp_path: Path) -> None:
    p = qg.Params(mass=431.5, k_psi=1.7e4, ratio=1.25, dt=0.0005, diagonal_coupling=True,
                  speed_source="commanded", pitch=1.5)
    d = p.to_dict()
    assert qg.Params.from_dict(d) == p
    text = p.to_toml()
    assert tomllib.loads(text) == d  # the TOML is the dict layout, value for value
    assert qg.Params.from_toml_str(text) == p
    f = tmp_path / "params.toml"
    f.write_text(text)
    back = qg.Params.from_toml(f)
    assert back == p
    assert back.to_dict() == d
    # Floats survive bit for bit.
    assert back.control.pitch.hex() == (1.5).hex() and back.body.mass.hex() == (431.5).hex()


def test_from_toml_reads_the_scenario_files_parameter_sections(tmp_path: Path) -> None:
    f = tmp_path / "p.toml"
    f.write_text(
        "dt = 0.002\n[body]\nmass = 400\n[control]\nk_y = 6.0e4\n[cpg]\nk_d = 2.0\nbeta0 = 0.6\n"
        "[energy]\nbasal = 1400.0\n[switching]\nratio = 1.3\n"
        '[[gaits]]\nname = "walk"\nbeta = 0.8\n[[gaits]]\nname = "trot"\nbeta = 0.5\n'
    )
    p = qg.Params.from_toml(f)
    assert (p.dt, p.body.mass, p.control.k_y, p.cpg.k_d) == (0.002, 400.0, 6.0e4, 2.0)
    assert (p.energy.basal, p.switching.ratio) == (1400.0, 1.3)
    assert [(g.name, g.beta) for g in p.gaits] == [("walk", 0.8), ("trot", 0.5)]
    # Everything else keeps its default.
    assert p.body.inertia == 130.0 and p.cpg.swing_time == 0.35


def test_from_toml_errors_name_file_line_and_key(tmp_path: Path) -> None:
    f = tmp_path / "bad.toml"
    f.write_text("[body]\nmass = 500.0\nlegs = 4\n")
    with pytest.raises(qg.ParamError) as e:
        qg.Params.from_toml(f)
    msg = str(e.value)
    assert "bad.toml:3" in msg and "legs" in msg
    f.write_text("[body]\nmass = \"heavy\"\n")
    with pytest.raises(TypeError) as t:
        qg.Params.from_toml(f)
    assert "body.mass" in str(t.value) and "bad.toml:2" in str(t.value)
    f.write_text("[body]\nmass = -3.0\n")
    with pytest.raises(qg.ParamError, match=r"body\.mass must be > 0, got -3"):
        qg.Params.from_toml(f)
    with pytest.raises(FileNotFoundError):
        qg.Params.from_toml(tmp_path / "missing.toml")


def test_replace_takes_field_names_sections_and_gaits() -> None:
    p = qg.Params()
    q = p.replace(mass=400, b_x=600.0)
    assert q.body.mass == 400.0 and q.control.b_x == 600.0
    assert p.body.mass == 500.0, "Params are immutable"
    r = p.replace(body={"mass": 450.0, "inertia": 120.0}, cpg=q.cpg)
    assert (r.body.mass, r.body.inertia, r.body.gravity) == (450.0, 120.0, 9.81)
    g1 = p.replace(gaits=[("walk", 0.7), ("trot", 0.5)], beta0=0.6)
    g2 = p.replace(gaits={"walk": 0.7, "trot": 0.5}, beta0=0.6)
    g3 = p.replace(gaits=[{"name": "walk", "beta": 0.7}, qg.Params().gaits[1]], cpg={"beta0": 0.6})
    assert g1 == g2 == g3
    assert g1.gait_names == ["walk", "trot"]
    assert p.replace(hip_offset=np.array([0.5, 0.5, -0.7, -0.7])).body.hip_offset == (0.5, 0.5, -0.7, -0.7)
    assert p.replace(mass=np.float64(420.0)).body.mass == 420.0
    assert p.replace(mass=np.int64(420)).body.mass == 420.0
    assert qg.Params(mass=400) == q.replace(b_x=500.0)


def test_repr_shows_only_changes_and_evaluates_back() -> None:
    assert repr(qg.Params()) == "Params()"
    p = qg.Params(mass=400.0, ratio=1.3)
    assert repr(p) == "Params(mass=400.0, ratio=1.3)"
    assert eval(repr(p), {"Params": qg.Params}) == p


def test_params_pickle_and_copy() -> None:
    p = qg.Params(mass=321.0, gaits=[("walk", 0.75), ("trot", 0.5)], beta0=0.6)
    assert pickle.loads(pickle.dumps(p)) == p
    assert copy.deepcopy(p) == p and copy.copy(p) == p


def test_model_closed_forms_match_spec_sections_7_and_8() -> None:
    m = qg.Model()
    b, yd, k2 = 60.0, 1.2, 1500.0
    k1 = 4 * b / yd**2
    assert m.k1 == pytest.approx(k1, rel=1e-15) and m.k2 == k2
    assert m.k1 == pytest.approx(166.6667, rel=1e-6)
    assert m.min_energy == pytest.approx(2 * math.sqrt(k1 * k2), rel=1e-15)
    assert m.switch_energy == pytest.approx(1.2 * 2 * math.sqrt(k1 * k2), rel=1e-15)
    # v0 = sqrt(K2/K1) / rho = 1, 3, 9 m/s (MODEL.md section 10).
    assert m.optimal_speeds == pytest.approx([1.0, 3.0, 9.0], rel=1e-12)
    x_up = 1.2 + math.sqrt(1.2**2 - 1)
    assert m.switch_speed_ratios == pytest.approx((x_up, 1 / x_up), rel=1e-15)
    assert qg.switch_speed_ratios(1.2) == pytest.approx((x_up, 1 / x_up), rel=1e-15)
    ups = [u for u, _ in m.predicted_switch_speeds]
    downs = [d for _, d in m.predicted_switch_speeds]
    assert ups[:2] == pytest.approx([x_up * 1.0, x_up * 3.0], rel=1e-12) and ups[2] is None
    assert downs[0] is None and downs[1:] == pytest.approx([3.0 / x_up, 9.0 / x_up], rel=1e-12)
    assert m.periods == pytest.approx([0.35 / 0.25, 0.35 / 0.5, 0.35 / 0.75], rel=1e-15)


def test_model_energy_is_eq_1_elementwise_and_eq_16_agrees() -> None:
    m = qg.Model()
    v = np.linspace(0.2, 12.0, 57)
    for beta in (0.75, 0.5, 0.25):
        rho = beta / (1 - beta)
        expected = m.k1 * rho * v + m.k2 / (rho * v)
        got = m.energy(v, beta)
        assert isinstance(got, np.ndarray) and got.shape == v.shape
        np.testing.assert_allclose(got, expected, rtol=1e-13)
        assert m.energy(float(v[3]), beta) == pytest.approx(expected[3], rel=1e-13)
        # Eq (16) from the amplitude of eq (15) gives the same energy.
        np.testing.assert_allclose(m.energy_from_amplitude(m.amplitude(v, beta)), expected, rtol=1e-10)
        np.testing.assert_allclose(m.speed_from_amplitude(m.amplitude(v, beta), beta), v, rtol=1e-12)
    grid = m.energy(np.ones((2, 3)), 0.5)
    assert grid.shape == (2, 3)
