"""Every crate's typed error reaches Python as an exception naming the field (one or more per crate)."""

import pickle

import numpy as np
import pytest

import cefas


def test_lti_input_error_names_the_matrix():
    with pytest.raises(cefas.InputError) as e:
        cefas.ss([[1.0, 2.0], [3.0, 4.0]], [[1.0], [0.0], [0.0]], [[1.0, 0.0]], [[0.0]])
    assert isinstance(e.value, cefas.LtiError) and isinstance(e.value, ValueError)
    assert e.value.field.lower().startswith("b"), e.value.field
    with pytest.raises(cefas.InputError) as e:
        cefas.care([[1.0, np.nan], [0.0, 1.0]], [[1.0], [0.0]], np.eye(2), [[1.0]])
    assert e.value.field.startswith("A"), e.value.field
    with pytest.raises(cefas.InputError) as e:
        cefas.stepinfo(cefas.tf([1.0], [1.0, 1.0]), SettlingTimeThreshold=2.0)
    assert e.value.field == "settling_threshold"


def test_lti_numerical_error_has_figures():
    # (A, B) not stabilizable: no stabilizing solution
    with pytest.raises(cefas.NumericalError) as e:
        cefas.care([[1.0, 0.0], [0.0, 2.0]], [[1.0], [0.0]], np.eye(2), [[1.0]])
    assert isinstance(e.value, cefas.LtiError) and isinstance(e.value, ArithmeticError)


def test_control_error_names_the_field():
    with pytest.raises(cefas.InputError) as e:
        cefas.pidtune(cefas.tf([1.0], [1.0, 1.0]), "PI", phase_margin=120.0)
    assert isinstance(e.value, cefas.ControlError)
    assert e.value.field == "phase_margin"


def test_sysid_error_names_the_field():
    with pytest.raises(cefas.InputError) as e:
        cefas.iddata(np.ones(10), np.ones(10), -1.0)
    assert isinstance(e.value, cefas.SysidError)
    assert e.value.field == "ts"


def test_plant_error_names_the_parameter():
    with pytest.raises(cefas.InputError) as e:
        cefas.plants.actuator({"load_mass_kg": -1.0})
    assert isinstance(e.value, cefas.PlantError)
    assert "load_mass_kg" in e.value.field
    with pytest.raises(cefas.InputError) as e:
        cefas.plants.actuator({"no_such_key": 1.0})
    assert e.value.field == "no_such_key"
    with pytest.raises(cefas.PlantError) as e:
        cefas.plants.linear_model("no_such_plant")
    assert e.value.field == "plant"


def test_rl_error_names_the_field():
    with pytest.raises(cefas.InputError) as e:
        cefas.train("tf21_sys", config={"agent": {"minibatch": 0}}, episodes=1)
    assert isinstance(e.value, (cefas.RlError, cefas.ReportError))
    assert "minibatch" in (e.value.field or "") or "minibatch" in str(e.value)


def test_report_error_names_the_key(tmp_path):
    bad = tmp_path / "scenario.toml"
    bad.write_text("no_such_key = 1\n")
    with pytest.raises(cefas.CefasError) as e:
        cefas.reproduce(str(tmp_path / "out"), scenario=str(bad))
    assert isinstance(e.value, cefas.InputError)
    assert "no_such_key" in str(e.value)


def test_errors_pickle():
    try:
        cefas.ss([[1.0]], [[1.0], [1.0]], [[1.0]], [[0.0]])
    except cefas.CefasError as err:
        back = pickle.loads(pickle.dumps(err))
        assert type(back) is type(err) and back.field == err.field and str(back) == str(err)
    else:
        raise AssertionError("no error")


def test_control_line_names_the_bad_key():
    with pytest.raises(cefas.InputError) as e:
        cefas.control_line("mpc", "pressure-step", config={"mpc": {"horizon": 3}})
    assert e.value.field == "horizon"
    with pytest.raises(cefas.InputError) as e:
        cefas.control_line("pid", "pressure-step", params={"actuator": {"voltage_limit_v": -3.0}})
    assert e.value.field == "actuator.voltage_limit_v" and isinstance(e.value, ValueError)
    with pytest.raises(cefas.InputError):
        cefas.control_line("foo", "pressure-step")
