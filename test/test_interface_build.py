"""A failing interface build names the step that failed and shows its log."""

from pathlib import Path
import shutil
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]


def test_broken_msg_fails_in_a_named_step(tmp_path):
    src = tmp_path / 'msg_defs'
    shutil.copytree(ROOT / 'msg_defs', src)
    (src / 'msg' / 'GraspTension.msg').write_text('float64[ sigma\n')   # not a valid field
    res = subprocess.run(
        ['bash', str(ROOT / 'tools' / 'build_interfaces.sh'), sys.prefix,
         str(tmp_path / 'build'), str(src)],
        capture_output=True, text=True, timeout=300)
    assert res.returncode != 0
    assert "graspil_interfaces: step 'cmake configure' failed" in res.stderr
    assert 'GraspTension' in res.stderr   # the log tail says which file is wrong
    # nothing of the broken package was installed over the good one
    from graspil_interfaces.msg import GraspTension
    assert hasattr(GraspTension(), 'sigma')
