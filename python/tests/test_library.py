# SPDX-License-Identifier: MIT
"""Finding and loading the library once; every handle freed."""

import gc
import os
import shutil
import subprocess
import sys

from conftest import LIB, ROOT, problem, same

ONCE = r"""
import os, sys, tensegrity
tensegrity.solve(sys.argv[1])
lib = tensegrity.load_library()
same = lib is tensegrity.load_library() and lib is tensegrity.load_library(os.environ["TENSEGRITY_LIB"])
files = set()
with open("/proc/self/maps") as f:
    for line in f:
        if "libtensegrity" in line:
            files.add(line.split()[-1])
try:
    tensegrity.load_library(sys.argv[2])
    other = "loaded"
except tensegrity.LibraryNotFound as e:
    other = str(e)
print(len(files), same, other)
"""


def test_loaded_once(tmp_path):
    copy = tmp_path / "libtensegrity.so.0"
    shutil.copy(LIB, copy)
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"))
    p = subprocess.run([sys.executable, "-c", ONCE, problem("problems/example1.json"),
                        str(copy)], env=env, capture_output=True, text=True, cwd="/")
    assert p.returncode == 0, p.stderr
    n, is_same, other = p.stdout.split(" ", 2)
    same("files mapped named libtensegrity", n, "1")
    same("load_library() returns the one library", is_same, "True")
    print("another copy asked for: %s" % other.strip())
    assert other.startswith("tensegrity: the library is already loaded from")


def test_not_found_message(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "python"),
               TENSEGRITY_LIB=str(tmp_path / "nothing.so"))
    p = subprocess.run([sys.executable, "-c", "import tensegrity; tensegrity.version()"],
                       env=env, capture_output=True, text=True, cwd="/")
    same("exit status", p.returncode, 1)
    last = p.stderr.strip().splitlines()
    print("\n".join(last[-4:]))
    assert any("nothing.so ($TENSEGRITY_LIB)" in line for line in last)
    assert "make python" in p.stderr


def test_handles_freed(tsg):
    # every library object the binding takes is released by its _free
    # function: after solves, paths, explorations, errors and a problem left
    # to the garbage collector, none is alive
    with tsg.load(problem("problems/example1.json")) as p:
        p.solve()
        p.solve(steps=3)
        p.path(to=0.2)
        p.explore(starts=10, threads=1)
        try:
            p.path(to=-1)
        except tsg.InputError:
            pass
        same("inside the with block: one problem", tsg.live_handles()["problem"], 1)
    tsg.solve({"prism": {"n": 3, "strut_length": 100,
                         "top": {"k": 0.5, "free_length": 35},
                         "bottom": {"k": 0.3, "free_length": 52},
                         "lateral": {"k": 1, "free_length": 80}},
               "steps": 2, "solver": {"max_iter": 1},
               "loads": [{"strut": "all", "force": [0, 0, -10], "at": 100}]})
    q = tsg.load(problem("problems/section2_5.json"))
    q.solve()
    del q
    gc.collect()
    same("handles alive at the end", tsg.live_handles(),
         {"problem": 0, "result": 0, "path": 0, "catalogue": 0})
    p = tsg.load(problem("problems/section2_5.json"))
    p.close()
    p.close()  # a second close does nothing
    try:
        p.solve()
    except ValueError as e:
        same("a closed problem", str(e), "tensegrity: the problem is closed")
