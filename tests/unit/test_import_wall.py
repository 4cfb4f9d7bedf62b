"""`cutting`, `sph` and `studies.cli` import without dolfinx (the FE import wall)."""

import subprocess
import sys


def test_cutting_and_sph_import_without_dolfinx():
    code = ("import sys, cutting, cutting.scene, cutting.laws, cutting.results, sph, fem, "
            "studies.cli; bad = [m for m in ('dolfinx', 'ufl', 'basix', 'ffcx') "
            "if m in sys.modules]; print(bad); sys.exit(1 if bad else 0)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_cutting_imports_with_dolfinx_blocked():
    """Even where dolfinx cannot be imported at all, cutting and sph import."""
    code = ("import sys; sys.modules['dolfinx'] = None; import cutting, cutting.scene, sph; "
            "cutting.load('baseline')")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
