#!/usr/bin/env python3
"""The stage check: every header under include/hudor/ includes only its own stage, earlier ones
and core/, in the order of the README's stage table ("The pipeline, and where each stage lives").

    scripts/check_stages.py [ROOT]            check ROOT (default: this checkout); exit 1 on a violation
    scripts/check_stages.py --targets [ROOT]  print, one line per header, the CMake targets it needs
                                              alone ("path=target+target", for tests/stages)

The table's rows are the stages, in order; the backquoted folders of its `headers` column are the
stage's folders (core/ is below every stage and includes only core/). A header may include its own
stage, an earlier one or core/; one that includes a later stage fails the check, named with its
line and both stages, and so does a folder of include/hudor/ that is in no row, a folder in two
rows, an include of a header that does not exist, or a quoted include not of the form
"hudor/<folder>/...". Both include forms are read: "hudor/..." and <hudor/...>.

The targets a header needs are found from what it and the hudor headers it includes reach:
<fcl/...> hudor::collision, <opencv2/dnn...> hudor::dnn (which links vision), the other
<opencv2/...> hudor::vision, <mujoco/...> and <GL/osmesa.h> hudor::mujoco (which links vision and
collision), ROS 1 headers hudor::ros (which links vision), <pybind11/...> hudor::python (which links
collision), <mpi.h> hudor::mpi; the rest hudor::hudor. Every target a header needs must be one its row's `target`
column names (or one a named target links), and every component target (not hudor::hudor) the
column names must be one that some header of the row needs: the table and the headers cannot
drift apart.
"""
import pathlib
import re
import sys

SECTION = "## The pipeline, and where each stage lives"
# A hudor header, in either form: "hudor/..." or <hudor/...>.
INCLUDE = re.compile(r'^\s*#\s*include\s*(?:"(hudor/[^"]+)"|<(hudor/[^>]+)>)')
QUOTED_INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
SYSTEM_INCLUDE = re.compile(r"^\s*#\s*include\s*<([^>]+)>")
# What a system include brings in, and the component target that provides it.
EXTERNAL = [
    (re.compile(r"^fcl/"), "collision"),
    (re.compile(r"^opencv2/dnn"), "dnn"),
    (re.compile(r"^opencv2/(?!dnn)"), "vision"),
    (re.compile(r"^(mujoco/|GL/osmesa)"), "mujoco"),
    (re.compile(r"^(ros/|sensor_msgs/|std_msgs/|geometry_msgs/)"), "ros"),
    (re.compile(r"^(pybind11/|Python\.h)"), "python"),
    (re.compile(r"^mpi\.h$"), "mpi"),
]
# Each component target links these others (CMakeLists.txt).
IMPLIES = {"hudor": set(), "collision": {"hudor"}, "vision": {"hudor"}, "dnn": {"hudor", "vision"},
           "mujoco": {"hudor", "vision", "collision"}, "ros": {"hudor", "vision"}, "python": {"hudor", "collision"},
           "mpi": {"hudor"}}


class Stage:
    def __init__(self, index, name, folders, targets, line):
        self.index, self.name, self.folders, self.targets, self.line = index, name, folders, targets, line

    def label(self):
        return f"'{self.name}' ({', '.join(f + '/' for f in self.folders)})"


def read_table(readme):
    """The stage rows of the README's table, in order."""
    lines = readme.read_text(encoding="utf-8").splitlines()
    try:
        start = lines.index(SECTION)
    except ValueError:
        sys.exit(f"{readme}: no section '{SECTION}'")
    stages, header = [], None
    for number, line in enumerate(lines[start + 1:], start + 2):
        if line.startswith("## "):
            break
        if not line.startswith("|"):
            if stages:
                break
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if header is None:
            header = [c.lower() for c in cells]
            continue
        if set(line.replace("|", "").strip()) <= set("-: "):
            continue
        row = dict(zip(header, cells))
        folders = re.findall(r"`([a-z_]+)/`", row.get("headers", ""))
        if not folders:
            sys.exit(f"{readme}:{number}: the stage row '{cells[0]}' names no folder in its 'headers' column")
        targets = set(re.findall(r"`hudor::([a-z_]+)`", row.get("target", "")))
        stages.append(Stage(len(stages), row.get("stage", cells[0]), folders, targets, number))
    if not stages:
        sys.exit(f"{readme}: the section '{SECTION}' has no stage table")
    return stages


def headers_of(include_root):
    return sorted(p for p in include_root.rglob("*") if p.is_file() and p.suffix in (".hpp", ".h"))


def targets_needed(include_root, headers):
    """For each header (path relative to include/): the minimal set of targets it needs alone."""
    direct, reach = {}, {}
    for h in headers:
        rel = h.relative_to(include_root).as_posix()
        needs, includes = set(), []
        for line in h.read_text(encoding="utf-8", errors="replace").splitlines():
            m = INCLUDE.match(line)
            if m:
                includes.append(m.group(1) or m.group(2))
                continue
            m = SYSTEM_INCLUDE.match(line)
            if m:
                needs |= {target for pattern, target in EXTERNAL if pattern.match(m.group(1))}
        direct[rel] = (needs, includes)

    def visit(rel, seen):
        if rel in reach:
            return reach[rel]
        if rel in seen or rel not in direct:
            return set()
        seen.add(rel)
        needs, includes = direct[rel]
        out = set(needs)
        for inc in includes:
            out |= visit(inc, seen)
        reach[rel] = out
        return out

    result = {}
    for rel in direct:
        needs = visit(rel, set()) or {"hudor"}
        implied = set().union(*(IMPLIES[t] for t in needs))
        result[rel] = sorted(needs - implied)
    return result


def check(root):
    root = pathlib.Path(root)
    readme, include_root = root / "README.md", root / "include"
    hudor = include_root / "hudor"
    stages = read_table(readme)
    errors = []
    stage_of = {"core": None}
    for stage in stages:
        for folder in stage.folders:
            if folder in stage_of:
                other = stage_of[folder]
                errors.append(f"{readme}:{stage.line}: folder {folder}/ is in stage '{stage.name}' and "
                              + (f"in stage '{other.name}'" if other else "is core/, below every stage"))
            stage_of[folder] = stage
    for folder in sorted(p.name for p in hudor.iterdir() if p.is_dir()):
        if folder not in stage_of:
            errors.append(f"{hudor / folder}: folder {folder}/ is in no row of the stage table ({readme}:{stages[0].line - 2})")
    for stage in stages:
        for folder in stage.folders:
            if not (hudor / folder).is_dir():
                errors.append(f"{readme}:{stage.line}: stage '{stage.name}' names {folder}/, which is not a folder of {hudor}")

    def rank(stage):
        return -1 if stage is None else stage.index

    headers = headers_of(include_root)
    for h in headers:
        folder = h.relative_to(hudor).parts[0]
        if folder not in stage_of:
            continue  # reported above
        own = stage_of[folder]
        for number, line in enumerate(h.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                quoted = QUOTED_INCLUDE.match(line)
                if quoted:
                    errors.append(f"{h.relative_to(root)}:{number}: includes \"{quoted.group(1)}\": include it as "
                                  f"\"hudor/<folder>/...\", the path the stage check reads")
                continue
            target = m.group(1) or m.group(2)
            parts = target.split("/")
            where = f"{h.relative_to(root)}:{number}"
            if not (include_root / target).is_file():
                errors.append(f"{where}: includes {target}, which does not exist")
                continue
            if len(parts) < 3:
                errors.append(f"{where}: includes {target}, which is in no stage folder")
                continue
            other = stage_of.get(parts[1], "missing")
            if other == "missing":
                continue  # its folder is reported above
            if rank(other) > rank(own):
                own_label = own.label() if own else "core/"
                errors.append(f"{where}: includes {target}: stage {own_label} includes the later stage {other.label()} "
                              f"(the README's stage table, {readme.name}:{other.line})")

    needed = targets_needed(include_root, headers)
    used = {stage.name: set() for stage in stages}
    for rel, targets in needed.items():
        stage = stage_of.get(rel.split("/")[1]) if rel.count("/") >= 2 else None
        if stage is None:
            continue
        covered = all(any(t == listed or t in IMPLIES[listed] for listed in stage.targets if listed in IMPLIES) for t in targets)
        if not covered:
            errors.append(f"include/{rel}: needs {' + '.join('hudor::' + t for t in targets)}, which no target of its stage "
                          f"'{stage.name}' provides ({readme.name}:{stage.line}: "
                          f"{', '.join('hudor::' + t for t in sorted(stage.targets)) or 'none'})")
        used[stage.name].update(targets)
    for stage in stages:
        for listed in sorted(stage.targets - used[stage.name] - {"hudor"}):
            errors.append(f"{readme}:{stage.line}: stage '{stage.name}' names hudor::{listed}, which none of its headers needs")
    return errors


def main(argv):
    args = [a for a in argv if a != "--targets"]
    root = pathlib.Path(args[0]) if args else pathlib.Path(__file__).resolve().parent.parent
    if "--targets" in argv:
        for rel, targets in sorted(targets_needed(root / "include", headers_of(root / "include")).items()):
            print(f"{rel}={'+'.join(targets)}")
        return 0
    errors = check(root)
    for e in errors:
        print(e, file=sys.stderr)
    if errors:
        print(f"check_stages: {len(errors)} problem(s)", file=sys.stderr)
        return 1
    print(f"check_stages: {len(headers_of(root / 'include'))} headers, each includes only its own stage, earlier ones and core/")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
