"""scenarios.wing_rock and scenarios.sweep on reduced cases: files, classification, determinism, bad input.

The tables are attached-flow tables on a 3-row lattice on the paper's grid, built once into a
run cache shared by the tests (serially), so the scenarios read them from the cache.
"""

import concurrent.futures as cf
import json

import numpy as np
import pytest

import aero
import flightsim as fs
import vlm
from scenarios import _roll, sweep, wing_rock

TABLE_ARGS = ["--attached", "--rows", "3", "--no-progress"]


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    """A run cache holding the attached 3-row tables on the paper's grid."""
    path = tmp_path_factory.mktemp("runs")
    aero.build_tables(
        vlm.delta_wing(rows=3),
        np.radians([20.0, 25.0, 30.0]),
        np.radians([0.0, 5.0, 10.0]),
        aero.SerialExecutor(),
        separation=False,
        progress=False,
        cache_dir=path,
    )
    return path


def _sinusoid(envelope, f_hz=2.0, duration_s=4.0, n=4001):
    t = np.linspace(0.0, duration_s, n)
    return t, envelope(t) * np.cos(2.0 * np.pi * f_hz * t + 0.3)


def test_classification_of_synthetic_histories():
    t, phi = _sinusoid(lambda t: np.radians(10.0) * np.exp(-0.5 * t))
    a = wing_rock.analyse_roll(t, phi)
    assert a["classification"] == "decay"
    assert a["frequency_hz"] == pytest.approx(2.0, rel=1e-3)
    assert a["cycle_ratio"] == pytest.approx(np.exp(-0.5 / 2.0), rel=1e-2)

    t, phi = _sinusoid(lambda t: np.full_like(t, np.radians(8.0)))
    a = wing_rock.analyse_roll(t, phi)
    assert a["classification"] == "limit cycle"
    assert a["amplitude_deg"] == pytest.approx(8.0, rel=1e-3)
    assert a["frequency_hz"] == pytest.approx(2.0, rel=1e-3)

    # growth that saturates onto a limit cycle: a limit cycle in the last half
    t, phi = _sinusoid(lambda t: np.radians(6.0) * np.tanh(0.2 + 1.5 * t), duration_s=8.0, n=8001)
    assert wing_rock.analyse_roll(t, phi)["classification"] == "limit cycle"
    assert wing_rock.analyse_roll(t, phi)["amplitude_deg"] == pytest.approx(6.0, rel=1e-3)

    t, phi = _sinusoid(lambda t: np.radians(1.0) * np.exp(0.4 * t))
    assert wing_rock.analyse_roll(t, phi)["classification"] == "growing"
    assert wing_rock.analyse_roll(t, phi, event="table range")["classification"] == "departed"

    # a decay into a jitter a millionth of the release (the coupled VLM's round-off level,
    # 1e-7 deg after a 10 deg release): still a decay, not a limit cycle of that amplitude
    t, phi = _sinusoid(lambda t: np.radians(10.0) * np.maximum(np.exp(-6.0 * t), 1e-8), duration_s=8.0, n=8001)
    assert wing_rock.analyse_roll(t, phi)["classification"] == "decay"
    assert wing_rock.analyse_roll(t, phi, floor_rad=1e-12)["classification"] == "limit cycle"

    t = np.linspace(0.0, 2.0, 201)  # aperiodic decay to rest
    assert wing_rock.analyse_roll(t, np.radians(5.0) * np.exp(-5.0 * t))["classification"] == "decay"
    with pytest.raises(ValueError):
        wing_rock.analyse_roll(t, t[:-1])


def test_wing_rock_scenario_reduced(tmp_path, cache_dir):
    out = tmp_path / "wr"
    rc = wing_rock.main(
        [
            "--sigma-deg",
            "20",
            "30",
            "--travel",
            "8",
            "--repeats",
            "1",
            "--out",
            str(out),
            "--cache-dir",
            str(cache_dir),
            *TABLE_ARGS,
        ]
    )
    assert rc == 0
    summary = json.loads((out / "wing_rock.json").read_text())
    assert [r["sigma_deg"] for r in summary["results"]] == [20.0, 30.0]
    for r in summary["results"]:
        for way in ("table", "coupled"):
            a = r[way]["analysis"]
            assert a["classification"] in _roll.CLASSES
            assert a["max_roll_deg"] == pytest.approx(10.0, abs=1e-6)
            assert r[way]["status"] == 0
        assert r["table"]["analysis"]["classification"] == "decay"  # the default model is roll-stable here
        assert r["cost_ratio_coupled_over_table"] > 1.0
    assert (out / "wing_rock.png").stat().st_size > 1000
    for name in ("roll_table_sigma20.csv", "roll_coupled_sigma30.csv"):
        assert (out / name).read_text().startswith("t [s],")


def test_levin_katz_preset_runs_each_wing_with_its_rig(tmp_path, cache_dir):
    """--preset levin-katz runs the 76 and the 80 deg delta, each with its rig inertia, release
    and incidences, into its own sub-folder; options given on the command line override the
    preset's (here the lattice, the incidences, the length and the tables' grid, to keep the
    test short)."""
    out = tmp_path / "lk"
    rc = wing_rock.main(
        [
            "--preset",
            "levin-katz",
            "--sigma-deg",
            "25",
            "--travel",
            "4",
            "--repeats",
            "1",
            "--no-coupled",
            "--out",
            str(out),
            "--cache-dir",
            str(cache_dir),
            *TABLE_ARGS,
            "--table-sigma-deg",
            "20",
            "25",
            "30",
            "--table-psi-deg",
            "0",
            "5",
            "10",
        ]
    )
    assert rc == 0
    for wing, aspect_ratio, inertia in (("ar1-76deg", 1.0, 0.05), ("ar0.705-80deg", 0.7053, 0.036)):
        s = json.loads((out / wing / "wing_rock.json").read_text())["settings"]
        assert s["wing"]["aspect_ratio"] == pytest.approx(aspect_ratio)
        assert (s["inertia_kg_m2"], s["phi0_deg"], s["coupling"], s["sigma_deg"]) == (inertia, 5.0, "explicit", [25.0])


def test_rig_inertia_sets_the_roll_frequency(tmp_path, cache_dir):
    """--inertia: four times the default aircraft's Ixx halves the roll frequency of the
    table model (omega = sqrt(-dL/dphi / I); the aerodynamic damping, zeta 0.09-0.14 here,
    moves the damped frequency by under 1 %: tolerance 3 %)."""
    freq = {}
    for name, extra in (("light", []), ("heavy", ["--inertia", str(4 * fs.default_aircraft().inertia[0, 0])])):
        out = tmp_path / name
        assert (
            wing_rock.main(
                [
                    "--sigma-deg",
                    "25",
                    "--travel",
                    "20",
                    "--repeats",
                    "1",
                    "--no-coupled",
                    "--out",
                    str(out),
                    "--cache-dir",
                    str(cache_dir),
                    *TABLE_ARGS,
                    *extra,
                ]
            )
            == 0
        )
        summary = json.loads((out / "wing_rock.json").read_text())
        freq[name] = summary["results"][0]["table"]["analysis"]["frequency_hz"]
    assert freq["heavy"] / freq["light"] == pytest.approx(0.5, rel=0.03)
    assert wing_rock.main(["--inertia", "-1", "--out", str(tmp_path / "bad"), *TABLE_ARGS]) == 2


def test_sweep_is_the_same_with_any_executor(tmp_path, cache_dir):
    common = [
        "--phi0-deg",
        "4",
        "8",
        "--sigma-deg",
        "20",
        "27.5",
        "--travel",
        "5",
        "--cache-dir",
        str(cache_dir),
        *TABLE_ARGS,
    ]
    assert sweep.main([*common, "--serial", "--out", str(tmp_path / "serial")]) == 0
    assert sweep.main([*common, "--workers", "2", "--out", str(tmp_path / "pool")]) == 0  # spawn pool
    args = sweep._parser().parse_args([*common, "--out", str(tmp_path / "threads")])
    with cf.ThreadPoolExecutor(2) as pool:
        sweep.run(args, executor=pool)
    serial = (tmp_path / "serial" / "sweep.csv").read_text()
    assert (tmp_path / "pool" / "sweep.csv").read_text() == serial
    assert (tmp_path / "threads" / "sweep.csv").read_text() == serial
    lines = serial.splitlines()
    assert lines[0].startswith("index [1],phi0_deg [deg],sigma_deg [deg],classification [-]")
    assert [ln.split(",")[:3] for ln in lines[1:]] == [
        ["0", "4", "20"],
        ["1", "8", "20"],
        ["2", "4", "27.5"],
        ["3", "8", "27.5"],
    ]
    summary = json.loads((tmp_path / "pool" / "sweep.json").read_text())
    assert [r["index"] for r in summary["rows"]] == [0, 1, 2, 3]
    assert (tmp_path / "pool" / "sweep.png").stat().st_size > 1000


@pytest.mark.slow
def test_sweep_through_dask_is_the_same(tmp_path, cache_dir):
    """dask.distributed's Client.get_executor() on a 2-process LocalCluster gives the serial
    sweep's CSV byte for byte (Aircraft and TableAero travel by pickle)."""
    distributed = pytest.importorskip(
        "distributed", reason="dask[distributed] is not installed (pip install -e .[test])"
    )
    common = ["--phi0-deg", "4", "8", "--sigma-deg", "20", "--travel", "5", "--cache-dir", str(cache_dir), *TABLE_ARGS]
    assert sweep.main([*common, "--serial", "--out", str(tmp_path / "serial")]) == 0
    args = sweep._parser().parse_args([*common, "--out", str(tmp_path / "dask")])
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        sweep.run(args, executor=client.get_executor())
    assert (tmp_path / "dask" / "sweep.csv").read_text() == (tmp_path / "serial" / "sweep.csv").read_text()


@pytest.mark.parametrize(
    "module, argv",
    [
        (wing_rock, ["--travel", "-1"]),
        (wing_rock, ["--phi0-deg", "20"]),  # outside the tables' psi range
        (wing_rock, ["--sigma-deg", "40"]),  # outside the tables' sigma range
        (sweep, ["--sigma-deg", "15"]),
        (sweep, ["--last-fraction", "0"]),
        (sweep, ["--workers", "0"]),
    ],
)
def test_bad_input_gives_exit_code_2(tmp_path, cache_dir, module, argv):
    assert module.main([*argv, "--out", str(tmp_path), "--cache-dir", str(cache_dir), *TABLE_ARGS]) == 2
