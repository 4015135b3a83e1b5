"""The encoder's line errors read from a file: JSON or one value a line, checked."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from planetias.scenarios.recordings.line_error_file import load_line_errors


def test_json_and_text_give_the_same_errors(tmp_path):
    errors = np.linspace(-2e-5, 2e-5, 16)
    (tmp_path / "a.json").write_text(
        json.dumps({"line_errors_rad": errors.tolist(), "method": "no-load recording"})
    )
    (tmp_path / "b.txt").write_text(
        "# line errors [rad]\n" + "\n".join(f"{float(e)!r}  # line" for e in errors) + "\n\n"
    )
    np.testing.assert_array_equal(load_line_errors(str(tmp_path / "a.json"), 16), errors)
    np.testing.assert_array_equal(load_line_errors(str(tmp_path / "b.txt"), 16), errors)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ('{"line_errors": [1]}', "no 'line_errors_rad' list"),
        ('{"line_errors_rad": [1, 2]}', "holds 2 line errors, the encoder has ppr=4 lines"),
        ("0\n0\nx\n0\n", "line 3: 'x' is not a number [rad]"),
        ('{"line_errors_rad": ["a", 1, 2, 3]}', "line errors must be numbers"),
        ("0\n0\nnan\n0\n", "line error 2 (of 0..3) is not finite"),
    ],
)
def test_bad_files_are_one_line(tmp_path, content, message):
    path = tmp_path / "e.txt"
    path.write_text(content)
    with pytest.raises(ValueError, match=re.escape(message)) as error:
        load_line_errors(str(path), 4)
    assert "\n" not in str(error.value) and str(path) in str(error.value)
