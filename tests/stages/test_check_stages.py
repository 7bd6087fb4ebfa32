#!/usr/bin/env python3
"""scripts/check_stages.py fails where it must: on copies of the README and include/ with one bad
change each, naming the header, the line and the stages; the unchanged copy passes.
    tests/stages/test_check_stages.py CHECK_STAGES_PY SOURCE_DIR"""
import pathlib
import shutil
import subprocess
import sys
import tempfile

check, source = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
failures = []


def insert(root, header, line, after):
    """Inserts line after the first line of include/hudor/<header> that starts with after; returns
    the new line's number."""
    path = root / "include" / "hudor" / header
    lines = path.read_text().splitlines()
    at = next(i for i, l in enumerate(lines) if l.startswith(after)) + 1
    lines.insert(at, line)
    path.write_text("\n".join(lines) + "\n")
    return at + 1


def swap_rows(root, first, second):
    readme = root / "README.md"
    lines = readme.read_text().splitlines()
    a = next(i for i, l in enumerate(lines) if l.startswith(f"| {first} |"))
    b = next(i for i, l in enumerate(lines) if l.startswith(f"| {second} |"))
    lines[a], lines[b] = lines[b], lines[a]
    readme.write_text("\n".join(lines) + "\n")


def add_folder(root):
    (root / "include" / "hudor" / "extra").mkdir()
    (root / "include" / "hudor" / "extra" / "a.hpp").write_text("#pragma once\n")


def case(name, change, expected):
    """On a copy changed by change(root) (which returns a line number or None): exit 0 when
    expected is None, else exit 1 with every string of expected(line) in the output."""
    with tempfile.TemporaryDirectory() as tmp:
        root = pathlib.Path(tmp)
        shutil.copy(source / "README.md", root / "README.md")
        shutil.copytree(source / "include", root / "include")
        line = change(root)
        p = subprocess.run([sys.executable, str(check), str(root)], capture_output=True, text=True)
        out = p.stdout + p.stderr
        want = [] if expected is None else expected(line)
        ok = p.returncode == (0 if expected is None else 1) and all(w in out for w in want)
        print(f"{'ok' if ok else 'FAILED'}: {name} (exit {p.returncode})")
        if not ok:
            failures.append(name)
            print("  expected: " + " | ".join(want) + "\n  output:\n" + out)


cases = [
    ("the unchanged tree passes", lambda root: None, None),
    ("sim/ including experiment/ fails, naming the header, its line and both stages",
     lambda root: insert(root, "sim/error.hpp", '#include "hudor/experiment/run_log.hpp"', "#include"),
     lambda n: [f"include/hudor/sim/error.hpp:{n}: includes hudor/experiment/run_log.hpp",
                "stage 'simulation' (sim/) includes the later stage 'experiment' (experiment/)"]),
    ("an angle-bracket include of a later stage fails too",
     lambda root: insert(root, "env/safety.hpp", "#include <hudor/pipeline/plot.hpp>", "#pragma once"),
     lambda n: [f"include/hudor/env/safety.hpp:{n}: includes hudor/pipeline/plot.hpp",
                "stage 'environment' (env/) includes the later stage 'learning loop' (pipeline/)"]),
    ("an angle-bracket include of a header that does not exist fails",
     lambda root: insert(root, "env/safety.hpp", "#include <hudor/env/nothing.hpp>", "#pragma once"),
     lambda n: [f"include/hudor/env/safety.hpp:{n}: includes hudor/env/nothing.hpp, which does not exist"]),
    ("an include of the same stage or an earlier one passes",
     lambda root: insert(root, "sim/error.hpp", '#include "hudor/env/environment.hpp"\n#include "hudor/sim/scene.hpp"', "#include"),
     None),
    ("core/ including a stage fails",
     lambda root: insert(root, "core/error.hpp", '#include "hudor/kinematics/sincos.hpp"', "#pragma once"),
     lambda n: [f"include/hudor/core/error.hpp:{n}: includes hudor/kinematics/sincos.hpp: stage core/ includes the later stage 'robot models'"]),
    ("the order is the table's: retargeting above collision fails",
     lambda root: swap_rows(root, "collision", "retargeting"),
     lambda n: ["include/hudor/retarget/table_clearance_ik.hpp", "stage 'retargeting' (retarget/) includes the later stage 'collision' (collision/)"]),
    ("a folder in no row of the table fails", add_folder, lambda n: ["folder extra/ is in no row"]),
    ("an include of a header that does not exist fails",
     lambda root: insert(root, "env/safety.hpp", '#include "hudor/env/nothing.hpp"', "#pragma once"),
     lambda n: [f"include/hudor/env/safety.hpp:{n}: includes hudor/env/nothing.hpp, which does not exist"]),
    ("a relative include fails (the check reads hudor/<folder>/ paths)",
     lambda root: insert(root, "sim/scene.hpp", '#include "tasks.hpp"', "#pragma once"),
     lambda n: [f"include/hudor/sim/scene.hpp:{n}: includes \"tasks.hpp\""]),
    ("a header that needs a target its row does not name fails",
     lambda root: insert(root, "reward/features.hpp", "#include <opencv2/core.hpp>", "#pragma once"),
     lambda n: ["include/hudor/reward/features.hpp: needs hudor::vision, which no target of its stage 'reward' provides"]),
]
for c in cases:
    case(*c)
print(f"check_stages.py on bad trees: {len(cases) - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
