"""HDF5 + XDMF lattice field output, read back through python/lbfe/fields.py."""

import os
import xml.etree.ElementTree as ET

import numpy as np

from lbfe.fields import list_steps, read_step, xdmf_steps


def test_poiseuille_fields_match_their_xdmf_index(run_lbfe, tmp_path):
    out = tmp_path / "out"
    p = run_lbfe("-scene", "poiseuille", "-n", "16", "-output", out)
    assert p.returncode == 0, p.stdout
    xmfs = [f for f in os.listdir(out) if f.endswith(".xmf")]
    assert xmfs, "no XDMF index written"
    xmf = out / xmfs[0]
    steps = xdmf_steps(str(xmf))
    assert steps
    for _, fname in steps:
        assert (out / fname).exists(), f"{fname} listed in the index but missing"
    name = xmfs[0][:-4]
    files = list_steps(str(out), name)
    assert [os.path.basename(f) for _, f in files] == [f for _, f in steps]
    fields = read_step(files[-1][1])
    dims = [int(x) for x in ET.parse(xmf).getroot().find(".//Topology").get("Dimensions").split()]
    assert list(fields["density"].shape) == dims
    assert list(fields["velocity"].shape) == dims + [3]
    # The channel profile: symmetric, maximal at the centre, the same sign everywhere.
    u = fields["velocity"][..., :].reshape(-1, 3)
    flow = np.abs(u).sum(axis=0).argmax()
    profile = u[:, flow]
    assert np.all(profile > 0) or np.all(profile < 0)
    np.testing.assert_allclose(profile, profile[::-1], rtol=1e-10)
    assert np.argmax(np.abs(profile)) in (len(profile) // 2 - 1, len(profile) // 2)
