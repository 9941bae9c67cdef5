"""colcon build of a copy of the repo: the console scripts land in lib/peel_ros/ where `ros2 run` looks."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
COLCON = Path(sys.executable).parent / "colcon"
EXECUTABLES = ("trajectory_generator", "sim_robot", "vision", "recorder")


@pytest.mark.skipif(not COLCON.exists(), reason="colcon is not installed in the venv (requirements.txt)")
def test_colcon_build_installs_executables_where_ros2_run_looks(tmp_path):
    src = tmp_path / "src" / "peel_ros"
    ignore = shutil.ignore_patterns(".git", ".venv", "build", "install", "log", "__pycache__", "*.egg-info",
                                    ".pytest_cache", "*.bag", "*.mcap", "out", "runs")
    shutil.copytree(REPO, src, ignore=ignore)
    env = dict(os.environ)
    env["PATH"] = f"{COLCON.parent}{os.pathsep}{env.get('PATH', '')}"
    r = subprocess.run([str(COLCON), "--log-base", str(tmp_path / "log"), "build", "--base-paths", str(src),
                        "--build-base", str(tmp_path / "build"), "--install-base", str(tmp_path / "install")],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, f"colcon build failed:\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    install = tmp_path / "install"
    code = (
        "import os, sys\n"
        "from ament_index_python.packages import get_package_prefix, get_package_share_directory\n"
        "prefix = get_package_prefix('peel_ros')\n"
        "share = get_package_share_directory('peel_ros')\n"
        "lib = os.path.join(prefix, 'lib', 'peel_ros')\n"
        "print(prefix); print(share); print(' '.join(sorted(os.listdir(lib))))\n"
    )
    env2 = dict(os.environ)
    env2["AMENT_PREFIX_PATH"] = str(install / "peel_ros")
    r2 = subprocess.run([sys.executable, "-c", code], env=env2, capture_output=True, text=True, timeout=60)
    assert r2.returncode == 0, r2.stderr
    prefix, share, listing = r2.stdout.strip().splitlines()
    assert Path(prefix) == install / "peel_ros"
    for exe in EXECUTABLES:
        p = Path(prefix) / "lib" / "peel_ros" / exe
        assert exe in listing.split() and os.access(p, os.X_OK), f"{exe} not executable in {p.parent}"
        shebang = p.read_text().splitlines()[0]
        assert shebang.startswith("#!") and Path(shebang[2:].split()[0]).exists(), shebang
    for f in ("package.xml", "config/arm.yaml", "urdf/peel_arm.urdf"):
        assert (Path(share) / f).is_file(), f
