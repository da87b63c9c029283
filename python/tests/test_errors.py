# SPDX-License-Identifier: MIT
"""Bad input: the reader's message, naming the field, as the CLI prints it."""

import json
import os

from conftest import ROOT, cli_error, same

# Bad problems that are valid JSON (the faults the reader finds in the
# fields, not in the syntax): read from a dict named as the file, the
# message is the one tests/bad/expected.txt holds and the CLI prints after
# "tensegrity: ".
SEMANTIC = ("negative_stiffness.json", "load_no_strut.json", "tie_bad_end.json",
            "unknown_key_nested.json", "unknown_method.json", "steps_zero.json",
            "prism_n2.json", "wrong_type.json", "missing_field.json", "ls_shrink_range.json")


def expected_messages():
    out = {}
    with open(os.path.join(ROOT, "tests/bad/expected.txt")) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            name, rc, message = line.rstrip("\n").split("\t")
            out[name] = (int(rc), message)
    return out


def test_bad_dicts_give_the_cli_message(tsg):
    expected = expected_messages()
    for name in SEMANTIC:
        rel = "tests/bad/" + name
        with open(os.path.join(ROOT, rel)) as f:
            d = json.load(f)
        rc, stderr = cli_error("solve", rel)
        try:
            tsg.load(d, name=rel)
        except tsg.InputError as e:
            same("%s: the message" % name, str(e), expected[name][1])
            same("%s: as the CLI's" % name, "tensegrity: %s\n" % e, stderr)
            same("%s: status (CLI exit %d)" % (name, rc), e.status, "TSG_EPARSE")
        else:
            raise AssertionError("%s: no exception" % name)


def test_bad_json_string_and_file(tsg):
    expected = expected_messages()
    rel = "tests/bad/syntax_error.json"
    with open(os.path.join(ROOT, rel)) as f:
        text = f.read()
    for how, f in (("loads", lambda: tsg.loads(text, name=rel)),
                   ("load(path)", lambda: tsg.load(rel))):
        cwd = os.getcwd()
        os.chdir(ROOT)
        try:
            f()
        except tsg.InputError as e:
            same("%s: the message, line:column" % how, str(e), expected["syntax_error.json"][1])
        else:
            raise AssertionError("%s: no exception" % how)
        finally:
            os.chdir(cwd)


def test_dict_that_is_not_json(tsg):
    try:
        tsg.load({"steps": float("nan")})
    except tsg.InputError as e:
        print("NaN in a dict: %s" % e)
        assert str(e).startswith("<dict>: (top level): cannot be written as JSON")
    else:
        raise AssertionError("no exception")
    try:
        tsg.load({"prism": {"n": 3}, "loads": [{"strut": 9}]})
    except tsg.InputError as e:
        print("a field named: %s" % e)
        assert str(e).startswith("<dict>: prism")
