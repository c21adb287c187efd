"""`graspsim bench`: the machine its figures name, its progress on stderr, the quick run."""

from __future__ import annotations

import io
import json
import sys
import types

import pytest

from graspsim import bench
from graspsim.bench.progress import BenchProgress
from graspsim.cli import main

X86 = """processor\t: 0
vendor_id\t: AuthenticAMD
model name\t: AMD EPYC 7B13 64-Core Processor
processor\t: 1
model name\t: AMD EPYC 7B13 64-Core Processor
"""
ARM = """processor\t: 0
BogoMIPS\t: 108.00
Features\t: fp asimd
Hardware\t: BCM2835
"""


@pytest.mark.parametrize("text, name", [(X86, "AMD EPYC 7B13 64-Core Processor"), (ARM, "BCM2835")])
def test_cpu_model_is_read_from_cpuinfo(tmp_path, text, name):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text(text)
    assert bench.cpu_model(cpuinfo) == name


def test_cpu_model_falls_back_to_platform(tmp_path, monkeypatch):
    monkeypatch.setattr(bench.platform, "processor", lambda: "")
    monkeypatch.setattr(bench.platform, "machine", lambda: "arm64")
    assert bench.cpu_model(tmp_path / "missing") == "arm64"
    (tmp_path / "indices").write_text("processor\t: 0\nprocessor\t: 1\n")
    assert bench.cpu_model(tmp_path / "indices") == "arm64"


def test_machine_names_cpu_and_cores():
    figures = bench.machine()
    assert figures["cpu"] and figures["cpu"] != "unknown"
    assert figures["cpu_cores"] >= 1 and 1 <= figures["cpu_cores_usable"] <= figures["cpu_cores"]
    assert figures["blas"]  # numpy's BLAS (openblas here), with any override in the environment


@pytest.fixture
def fake_section(monkeypatch):
    """A section module that records how it was called and reports three steps."""
    calls = []
    module = types.ModuleType("graspsim_test_fake_section")

    def run(object_name, *, trials, seed, quick, report):
        calls.append({"object": object_name, "trials": trials, "seed": seed, "quick": quick})
        for done in range(1, 4):
            report(done, 3, f"step {done}")
        return {"fake_trials": 4 if quick else 12}

    module.run = run
    monkeypatch.setitem(sys.modules, module.__name__, module)
    monkeypatch.setattr(bench, "SECTIONS", {"fake": module.__name__})
    return calls


def test_run_bench_names_machine_and_mode_and_times_sections(fake_section):
    figures = bench.run_bench(quick=True)
    assert fake_section == [{"object": None, "trials": None, "seed": 0, "quick": True}]
    keys = list(figures)
    assert keys[:6] == [
        "cpu", "cpu_cores", "cpu_cores_usable", "blas", "load_average_start", "bench_mode",
    ]  # fmt: skip
    assert figures["bench_mode"] == "quick" and figures["fake_trials"] == 4
    assert set(figures["bench_section_wall_s"]) == {"fake"} and figures["bench_wall_s"] >= 0
    assert bench.run_bench()["bench_mode"] == "full"


def test_progress_writes_plain_lines_when_not_a_terminal(fake_section):
    stream = io.StringIO()
    with BenchProgress("bench --quick", stream=stream, every_s=0.0) as progress:
        bench.run_bench(quick=True, progress=progress)
    lines = stream.getvalue().splitlines()
    assert lines[0] == "bench --quick: fake (1/1) started"
    assert "bench --quick: fake (1/1) 2/3 steps" in lines[2] and "(step 2)" in lines[2]
    assert lines[-2].startswith("bench --quick: fake (1/1) done in ")
    assert lines[-1].startswith("bench --quick: done in ")


def test_progress_disabled_is_silent(fake_section):
    stream = io.StringIO()
    with BenchProgress(stream=stream, enabled=False) as progress:
        bench.run_bench(progress=progress)
    assert stream.getvalue() == ""


def test_bench_cli_keeps_stdout_json_and_reports_progress_on_stderr(capsys):
    argv = ["bench", "--section", "planning", "--quick", "--trials", "3", "--json"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    figures = json.loads(captured.out)
    assert figures["bench_mode"] == "quick" and figures["cpu"] and figures["cpu_cores"] >= 1
    assert figures["planning_attempts"] == 3
    assert "bench --quick: planning (1/1) started" in captured.err
    assert "bench --quick: planning (1/1) done in" in captured.err


def test_planning_reports_reachability_apart_from_time():
    from graspsim.bench import planning

    figures = planning.run(trials=6)
    reasons = figures["planning_reasons"]
    assert figures["planning_attempts"] == sum(reasons.values()) == 6
    assert figures["planning_planned"] == reasons.get("ok", 0)
    assert figures["planning_reachable_share"] == pytest.approx(figures["planning_planned"] / 6)
    assert 0 <= figures["planning_refused_by_reach_bound"] <= reasons.get("unreachable", 0)
    assert figures["planning_collision_check_us"] > 0 and figures["ik_iteration_ms"] > 0
    assert figures["planning_wall_over_cpu"] > 0
    if figures["planning_planned"]:
        assert figures["planning_median_ik_plus_rrt_ms_planned"] > 0
    if figures["planning_refused_by_reach_bound"] < 6:  # work counted past the bound
        assert figures["planning_median_qp_solves_past_reach_bound"] > 0
        assert figures["planning_median_collision_checks_past_reach_bound"] > 0
        assert figures["planning_attempt_in_ik_iterations"] > 0


def test_robust_reports_adaptive_cost_and_agreement_on_a_tiny_run():
    """One coke-can grasp, lift and clean, at K = 3 (the section's own: all six labels, K 8):
    the keys, the counts, and figures physics could break (adaptive costs no more than all K)."""
    from graspsim.bench import robust

    figures = robust.run("coke_can", trials=1, worlds=3, labels=("lift", "clean"))
    assert figures["robust_k"] == 3 and figures["robust_min_trials"] == 2
    assert figures["robust_grasps"] == 1 and figures["robust_labels_compared"] == 2
    for key in (
        "robust_full_k_agreement",
        "robust_retest_agreement",
        "nominal_retest_agreement",
        "robust_nominal_agreement",
        "robust_all_k_share",
    ):
        assert 0.0 <= figures[key] <= 1.0, key  # fmt: skip
    # Adaptive K: one world at least, all 3 at most, per label; so the cost lies between one
    # perturbed world's and all K's (each perturbed world costs about a nominal label).
    assert 1.0 <= figures["robust_worlds_per_label"] <= 3.0
    assert 1.5 < figures["robust_cost_ratio"] <= figures["robust_cost_ratio_full_k"] < 5.0
    assert figures["robust_cpu_ratio"] > 1.0
    assert len(figures["robust_disagreements"]) == round(
        2 * (1 - figures["robust_full_k_agreement"])
    )


def test_views_reports_render_rate_stored_bytes_and_the_job_ratio_on_a_tiny_run():
    """Two 64x48 views of the can and a one-grasp lift job with and without 2 views: the keys,
    the counts, and figures the renderer or the writer could break."""
    from graspsim.bench import views

    figures = views.run(
        "coke_can", trials=1, views=2, image_size=(64, 48), job_views=2, actions="lift"
    )
    assert figures["views_rendered"] == 2 and figures["views_image_size"] == [64, 48]
    assert figures["views_per_s"] > 0 and figures["views_per_s_noisy"] > 0
    assert figures["observed_candidates"] > 0 and figures["observed_candidates_s"] > 0
    # A 64x48 view holds 64*48*(3 + 4 + 2) = 27648 bytes raw (and 200 of camera); gzip keeps
    # some, never none.
    assert 500 < figures["view_bytes_stored"] < 30000
    assert figures["views_job_grasps"] == 1 and figures["views_job_views"] == 2
    assert figures["no_views_job_s"] > 0 and figures["views_job_s"] > 0
    ratio = figures["views_job_s"] / figures["no_views_job_s"]
    assert figures["views_job_time_ratio"] == pytest.approx(ratio, rel=0.02)
    assert figures["views_job_time_ratio"] > 0.5  # the same labelling, plus the views
    added = figures["views_job_s"] - figures["no_views_job_s"]
    assert figures["views_added_s_per_object"] == pytest.approx(added, abs=0.02)
    share = added / (50 * figures["no_views_job_s"])
    assert figures["views_added_share_default_job_est"] == pytest.approx(share, abs=1e-3)
