"""The same numbers as the command line, bit for bit, and the same refusals."""

import json
import re

import naive_control as nc
import pytest

from conftest import REPOSITORY


def test_nominal_is_the_command_lines_bit_for_bit(cli_json):
    ours = nc.nominal(["pd", "homogeneous", "lqg-of"]).data
    theirs = cli_json("nominal", "--controllers", "pd,homogeneous,lqg-of")
    assert ours == theirs


def test_a_sweep_is_the_command_lines_bit_for_bit(cli_json):
    ours = nc.sweep("delay", ["pd", "csmc"], values=[0.1, 0.3]).data
    theirs = cli_json("sweep", "delay", "--controllers", "pd,csmc", "--values", "0.1,0.3")
    assert ours == theirs
    assert nc.Study(ours).nast("pd", 0.3) == theirs["controllers"][0]["points"][1]["nast"]


def test_a_noise_sweep_keeps_its_seed(cli_json):
    settings = {"values": [0.01], "seed": 7, "horizon": 40.0, "dt": 2e-3}
    ours = nc.sweep("noise", "pd", **settings).data
    theirs = cli_json(
        "sweep", "noise", "--controllers", "pd", "--values", "0.01", "--seed", "7",
        "--horizon", "40", "--dt", "0.002",
    )
    assert ours == theirs


def test_a_study_file_is_the_command_lines_bit_for_bit(cli_json):
    path = REPOSITORY / "studies" / "example.toml"
    overrides = {"filtered-pd.d[0][0]": -1.1}
    ours = nc.run(path, set=overrides).data
    theirs = cli_json("run", str(path), "--set", "filtered-pd.d[0][0]=-1.1")
    # the file's name is echoed as given
    assert ours == theirs


@pytest.mark.parametrize(
    "call, args",
    [
        (lambda: nc.controller("pd", k1=-1), ["nominal", "--controllers", "pd", "--set", "pd.k1=-1"]),
        (lambda: nc.controller("pdx"), ["nominal", "--controllers", "pdx"]),
        (lambda: nc.nominal("pd", dt=0.0), ["nominal", "--controllers", "pd", "--dt", "0"]),
        (lambda: nc.sweep("delay", "pd", values=[-1.0]), ["sweep", "delay", "--controllers", "pd", "--values", "-1"]),
        (lambda: nc.sweep("dlay", "pd"), ["sweep", "dlay", "--controllers", "pd"]),
        (lambda: nc.nominal("pd", max_steps=1e3), ["nominal", "--controllers", "pd", "--max-steps", "1e3"]),
    ],
)
def test_bad_input_raises_value_error_with_the_command_lines_message(cli, call, args):
    code, _, err = cli(*args)
    assert code == 2
    with pytest.raises(ValueError) as raised:
        call()
    # the same message, naming the keyword (max_steps) where the command line names its flag
    keywords = re.sub(r"--([a-z][a-z-]*)", lambda m: m.group(1).replace("-", "_"), err.strip())
    assert keywords == f"error: {raised.value}"


def test_margins_are_the_command_lines_bit_for_bit(cli_json):
    settings = ["--tests", "mass,delay", "--tol", "0.05", "--horizon", "60", "--dt", "0.002"]
    theirs = cli_json("margins", "--controllers", "pd,saturation", *settings)
    ours = nc.margins(["pd", "saturation"], tests=["mass", "delay"], tol=0.05, horizon=60.0,
                      dt=2e-3)
    assert dict(ours) == theirs
    delay = next(m for m in theirs["controllers"][0]["margins"] if m["side"]["test"] == "delay")
    assert ours.margin("pd", "delay") == delay


def test_a_monte_carlo_is_the_command_lines_bit_for_bit(cli):
    path = REPOSITORY / "studies" / "uncertain-mass-delay.toml"
    code, out, err = cli("montecarlo", str(path), "--samples", "6", "--seed", "3")
    assert code == 0, err
    lines = [json.loads(line) for line in out.splitlines()]
    ours = nc.montecarlo(path, 6, seed=3)
    assert ours["montecarlo"] == lines[0]["montecarlo"]
    assert ours["samples"] == lines[1:-1]
    assert ours["summary"] == lines[-1]["summary"]
    assert len(ours.to_pandas()) == 6 * 3


def printed(cli, *args):
    """The JSON document `naive-control ARGS...` prints to a pipe (its default format there),
    whose `command` field is then these arguments alone."""
    code, out, err = cli(*args)
    assert code == 0, err
    return json.loads(out)


def test_a_worst_case_is_the_command_lines_bit_for_bit(cli):
    path = REPOSITORY / "studies" / "uncertain-mass-delay.toml"
    ours = nc.worst_case(path, budget=16, seed=2)
    theirs = printed(cli, "worst-case", str(path), "--budget", "16", "--seed", "2")
    assert ours == theirs
    worst = ours.point("pd")
    at = dict(worst["point"])
    again = nc.worst_case(path, at=at)
    theirs = printed(cli, "worst-case", str(path),
                      *[arg for a in worst["at_args"] for arg in ("--at", a.split(" ")[-1])])
    assert again == theirs
    assert again["command"] == worst["rerun"]
    assert again.point("pd")["nast"] == worst["nast"]
    assert list(ours.to_pandas()["controller"]) == ["pd", "homogeneous", "filtered-pd"]


def test_a_box_given_by_keys_is_the_command_lines_bit_for_bit(cli):
    box = {"mass": "uniform:0.5:2", "delay": "uniform:0.01:0.2"}
    ours = nc.worst_case(uncertain=box, controllers=["pd", "csmc"], budget=14, horizon=60.0)
    theirs = printed(cli, "worst-case", "--controllers", "pd,csmc", "--uncertain",
                      "mass=uniform:0.5:2", "--uncertain", "delay=uniform:0.01:0.2",
                      "--horizon", "60", "--budget", "14")
    assert ours == theirs
    code, out, err = cli("montecarlo", "--controllers", "pd,csmc", "--uncertain",
                         "mass=uniform:0.5:2", "--uncertain", "delay=uniform:0.01:0.2",
                         "--horizon", "60", "--samples", "5", "--seed", "4")
    assert code == 0, err
    lines = [json.loads(line) for line in out.splitlines()]
    ours = nc.montecarlo(uncertain=box, controllers=["pd", "csmc"], samples=5, seed=4,
                         horizon=60.0)
    assert ours["montecarlo"] == lines[0]["montecarlo"]
    assert ours["samples"] == lines[1:-1]
    assert ours["summary"] == lines[-1]["summary"]


def test_the_integrators_tuning_is_the_command_lines_bit_for_bit(cli):
    ours = nc.tune("pd", objective="integrator", budget=12, seed=1)
    theirs = printed(cli, "tune", "--controller", "pd", "--objective", "integrator",
                     "--budget", "12", "--seed", "1")
    assert ours == theirs
    tuned = ours.controller()
    assert (tuned.name, tuned.integrator) == ("pd", ours["gain"])


def test_a_study_files_controller_is_tuned_as_the_command_line_tunes_it(cli):
    path = REPOSITORY / "studies" / "mass-delay.toml"
    ours = nc.tune("filtered-pd", study=path, budget=14, seed=3)
    theirs = printed(cli, "tune", "--study", str(path), "--controller", "filtered-pd",
                     "--budget", "14", "--seed", "3")
    assert ours == theirs
    with pytest.raises(ValueError, match="study file's controller"):
        ours.controller()


def test_a_law_given_by_matrices_in_python_tunes_as_in_a_study_file(cli):
    mine = nc.state_space([[-5.0]], [[0.0, 5.0]], [[-1.2]], [[-1.0, 0.0]], name="filtered-pd",
                          tune={"c[0][0]": (-5.0, -0.1), "d[0][0]": (-5.0, -0.1)})
    ours = nc.tune(mine, budget=14, seed=3)
    path = REPOSITORY / "studies" / "mass-delay.toml"
    theirs = printed(cli, "tune", "--study", str(path), "--controller", "filtered-pd",
                     "--budget", "14", "--seed", "3")
    assert {k: v for k, v in ours.items() if k != "set_args"} == {
        k: v for k, v in theirs.items() if k != "set_args"}
    tuned = ours.controller()
    assert tuned.params["d[0][0]"] == ours["params"]["d[0][0]"]
    assert nc.nominal(tuned).nast("filtered-pd") == ours["nast"]


def test_a_built_in_controller_object_tunes_as_its_id():
    start = nc.controller("pd", k1=2.0)
    assert nc.tune(start, budget=14, seed=1) == nc.tune("pd", budget=14, seed=1, k1=2.0)


@pytest.mark.parametrize("call, words", [
    (lambda: nc.state_space([[-5.0]], [[0.0, 5.0]], [[-1.2]], [[-1.0, 0.0]],
                            tune={"e[0][0]": (0.0, 1.0)}), "not an entry of the law's matrices"),
    (lambda: nc.state_space([[-5.0]], [[0.0, 5.0]], [[-1.2]], [[-1.0, 0.0]],
                            tune={"d[0][0]": (1.0, -1.0)}), "lo < hi"),
    (lambda: nc.tune(nc.state_space([[-5.0]], [[0.0, 5.0]], [[-1.2]], [[-1.0, 0.0]])),
     "no parameter to tune: name the entries"),
    (lambda: nc.tune(nc.controller("pd", integrator=0.1)), "without the ad hoc integrator"),
    (lambda: nc.tune(nc.controller("pd"), k1=2.0), "with_params"),
])
def test_bad_tunings_are_refused(call, words):
    with pytest.raises(ValueError) as caught:
        call()
    assert words in str(caught.value)
