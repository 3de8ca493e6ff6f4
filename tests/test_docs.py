"""The documentation site builds with ``mkdocs build --strict`` (mkdocs.yml: docs/ and the API
reference from the docstrings), the reference is not empty, and every link from docs/ to a file
outside it (../README.md, ../results/...) names a file in the repository.

mkdocs cannot resolve links outside docs/, so mkdocs.yml logs them at INFO instead of failing;
this test is what catches a stale one.
"""

import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
NOT_FOUND = re.compile(r"Doc file '([^']+)' contains a link '([^']+)', but the target is not found")


def test_docs_build_strict_with_api_reference(tmp_path):
    site = tmp_path / "site"
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
    )
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log

    page = site / "reference" / "envs" / "index.html"
    assert page.is_file(), sorted(p.relative_to(site).as_posix() for p in site.rglob("*.html"))
    html = page.read_text(encoding="utf-8")
    assert 'id="envs.prosthetic_grasp_v1.ProstheticGraspEnv"' in html
    # A phrase of ProstheticGraspEnv's docstring: the reference is built from the source.
    assert "A single-DOF, three-fingered prosthetic hand" in html

    # Links that leave docs/ are only logged; each must name a file that exists.
    missing = []
    for doc, link in NOT_FOUND.findall(log):
        target = (REPO / "docs" / doc).parent / link.split("#", 1)[0]
        if not link.startswith("../") or not target.resolve().exists():
            missing.append(f"docs/{doc}: {link}")
    assert not missing, "broken links:\n" + "\n".join(missing)


# A path in backquotes, from the top of the repository, into the committed results or agents.
NAMED_PATH = re.compile(r"`((?:results|agents)/[^`\s]+)`")


def test_every_results_and_agents_path_a_markdown_file_names_is_tracked():
    tracked = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    folders = {parent.as_posix() for name in tracked for parent in Path(name).parents}
    named = 0
    missing = []
    for doc in [name for name in tracked if name.endswith(".md")]:
        for match in NAMED_PATH.finditer((REPO / doc).read_text(encoding="utf-8")):
            path = match.group(1).split("#", 1)[0].rstrip("/")
            if any(c in path for c in "*<{["):  # a pattern or a placeholder, not one path
                continue
            named += 1
            if path not in tracked and path not in folders:
                missing.append(f"{doc}: {path}")
    assert named > 50  # the pattern still finds the paths the reports name
    # A file an ignore rule keeps out of git, or one since moved, would be missing here.
    assert not missing, "named but not in the repository:\n" + "\n".join(missing)
