"""Start-up: `import swimoc` and `swimoc simulate` stay light (lazy imports), checked in a fresh interpreter."""

import json
import os
import subprocess
import sys

HEAVY = ("matplotlib", "scipy.interpolate", "swimoc.atlas", "xarray")


def _loaded_after(code: str) -> dict:
    probe = f"{code}\nimport json, sys\nprint(json.dumps({{m: m in sys.modules for m in {HEAVY + ('casadi',)!r}}}))"
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_import_swimoc_loads_no_heavy_module():
    loaded = _loaded_after("import swimoc")
    assert not any(loaded.values()), loaded


def test_public_names_still_resolve():
    loaded = _loaded_after("from swimoc import ExternalSwimmer, Params, Sinusoid, periodic_orbit\n"
                           "o = periodic_orbit(ExternalSwimmer(Params.paper(0.15, 0.4)), Sinusoid(1.0))\n"
                           "assert o.success")
    assert loaded["casadi"] and not any(loaded[m] for m in HEAVY), loaded


def test_simulate_command_loads_neither_plotting_nor_atlas():
    loaded = _loaded_after("from swimoc.cli import main\n"
                           "import contextlib, io\n"
                           "with contextlib.redirect_stdout(io.StringIO()):\n"
                           "    rc = main(['simulate', 'external', '--rho', '0.15', '--eps', '0.4', '--gait', "
                           "'sine:amplitude=1', '--json'])\n"
                           "assert rc == 0")
    assert not any(loaded[m] for m in HEAVY), loaded
