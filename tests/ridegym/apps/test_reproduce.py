"""The seed paper's studies reproduced (quick mode): files, the paper's qualitative findings, gPC against MC."""

import json

import numpy as np
import pytest

from ridegym.apps.reproduce import reproduce


@pytest.mark.slow  # about a minute: CI runs it (pytest -m slow)
def test_reproduce_quick_report(tmp_path):
    res = reproduce(str(tmp_path), quick=True, progress=False)
    for f in ("report.md", "report.html", "results.json", "fig08_time_resolved.png", "fig09_pdf.png", "fig11_road_classes.png",
              "fig12_pdfs.png", "fig13_stiffness_maps.png", "fig14_damping_maps.png"):
        assert (tmp_path / f).stat().st_size > 1000, f
    t3 = res["table3"]
    # the paper's finding: translational parameters spread the ride index far more than torsional ones
    assert min(t3[k]["std"] for k in ("k1", "k3", "c1", "c3")) > 10 * max(t3[k]["std"] for k in ("kT1", "kT2",
                                                                                               "cT1", "cT2"))
    # rougher roads, larger ride index and spread (Fig. 11)
    m = res["fig11"]["k1"]
    assert np.all(np.diff(m["mean"]) > 0) and np.all(np.diff(m["std"]) > 0)
    for v in res["gpc_vs_mc"].values():
        assert v["gpc_mean"] == pytest.approx(v["mc_mean"], rel=0.01)
    assert json.loads((tmp_path / "results.json").read_text())["quick"] is True
