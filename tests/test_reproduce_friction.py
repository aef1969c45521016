"""`pushsense reproduce friction`: its options are checked, and a tiny run
gives a table, a plot and the target's verdict."""

import json

import pytest
from pushsense.reproduce_friction import format_friction, friction_study, plot_friction


@pytest.mark.parametrize(
    "kw, field",
    [
        ({"tests": 0}, "tests"),
        ({"seed": -1}, "seed"),
        ({"rate": 0}, "rate"),
        ({"mu_c": [-0.1]}, "mu_c"),
        ({"mu_c": [0.1, 0.1]}, "mu_c"),
        ({"mu_c": []}, "mu_c"),
        ({"variants": ["two_bridge"]}, "variants"),
        ({"rows": ["ellipse-ellipse"]}, "rows"),
        ({"observers": ["ekf"]}, "observers"),
        ({"observers": []}, "observers"),
        ({"gho_rows": ["a_F-1"]}, "gho_rows"),
    ],
)
def test_bad_options_name_the_field(kw, field):
    with pytest.raises(ValueError, match=f"^{field}:"):
        friction_study(**kw)


def test_a_tiny_run_gives_a_table_a_plot_and_the_target(tmp_path):
    res = friction_study(
        tests=1,
        rate=100.0,
        mu_c=[0.213],
        variants=["contact", "force_direction"],
        rows=["disk-polygon"],
        progress=False,
    )
    json.dumps(res)
    assert [c["variant"] for c in res["cells"]] == ["contact", "force_direction"]
    # The same stream for both two-bridge variants; the force direction is the one that fits it.
    fd = res["cells"][1]["rows"]["disk-polygon"]
    assert fd["tests"] == 1 and fd["successes"] == 1
    text = format_friction(res)
    assert "| 0.213 | force_direction |" in text and "not evaluated" in text  # three_bridge not run
    plot_friction(res, tmp_path / "f.png")
    assert (tmp_path / "f.png").stat().st_size > 1000


def test_a_tiny_gho_run_gives_its_table_and_target(tmp_path):
    res = friction_study(
        tests=1,
        rate=200.0,
        mu_c=[0.0, 0.213],
        variants=["force_direction", "three_bridge"],
        observers=["gho"],
        gho_rows=["a_F-0"],
        progress=False,
    )
    json.dumps(res)
    assert res["cells"] == [] and len(res["gho_cells"]) == 4
    assert [c["model"] for c in res["gho_cells"]] == ["frictionless"] * 2 + ["rolling"] * 2
    # The three-bridge contact at the paper's mu_c: this push is found.
    tb = res["gho_cells"][3]
    assert (tb["mu_c"], tb["variant"], tb["rows"]["a_F-0"]["successes"]) == (0.213, "three_bridge", 1)
    assert set(res["gho_target"]["by_variant"]) == {"force_direction", "three_bridge"}
    text = format_friction(res)
    assert "GHO, known edge" in text and "| 0.213 | three_bridge |" in text and "GHO target" in text
    plot_friction(res, tmp_path / "g.png")
    assert (tmp_path / "g.png").stat().st_size > 1000


def test_a_cell_run_on_some_rows_reads_not_run_and_is_not_pooled_in_the_plot(tmp_path):
    # Cells of separate runs merged into one result: the contact variant at
    # mu_c 0.1 was run on one row only.
    def row(k, n=10):
        return {"tests": n, "successes": k, "ratio": k / n, "strict_successes": k, "strict_ratio": k / n}

    def cell(mu, variant, rows):
        n = sum(r["tests"] for r in rows.values())
        k = sum(r["successes"] for r in rows.values())
        return {"mu_c": mu, "variant": variant, "rows": rows, "pooled": {"tests": n, "successes": k, "ratio": k / n}}

    both = ["disk-ellipse", "disk-polygon"]
    res = {
        "settings": {
            "tests_per_row": 10,
            "seed": 0,
            "rate_hz": 2000.0,
            "rows": both,
            "gho_rows": [],
            "variants": ["contact", "force_direction"],
        },
        "wall_s": 1.0,
        "cells": [
            cell(0.0, "contact", {k: row(9) for k in both}),
            cell(0.1, "contact", {"disk-polygon": row(1)}),
            cell(0.1, "force_direction", {k: row(9) for k in both}),
        ],
        "gho_cells": [],
        "target": {"mu_c": 0.213, "variants": ["force_direction"], "pooled_at_least": 0.9, "met": None, "note": "-"},
        "gho_target": {"by_variant": {}},
    }
    text = format_friction(res)
    assert "| 0.1 | contact | not run | 1/10 10% (strict 10%) | **1/10 10.0%** |" in text
    plot_friction(res, tmp_path / "p.png")
    assert (tmp_path / "p.png").stat().st_size > 1000
