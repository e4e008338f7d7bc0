"""require_extra: a missing package is one InputError naming the extra; a Ctrl-C that a
package's own import turned into an ImportError stays a Ctrl-C (exit 130, not 'not installed')."""

import sys

import pytest

from fowt_tune.inputs.errors import InputError, require_extra


def _install(monkeypatch, tmp_path, name, body):
    (tmp_path / f"{name}.py").write_text(body)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delitem(sys.modules, name, raising=False)


def test_a_missing_package_names_the_extra():
    with pytest.raises(InputError, match=r"needs the 'plots' extra .*pip install"):
        require_extra("fowt_tune_no_such_package", "plots", "figures")


def test_a_ctrl_c_turned_into_import_error_is_a_ctrl_c(monkeypatch, tmp_path):
    _install(monkeypatch, tmp_path, "fowt_tune_interrupted_pkg",
             "try:\n    raise KeyboardInterrupt\nexcept BaseException:\n"
             "    raise ImportError('cannot import a helper')\n")
    with pytest.raises(KeyboardInterrupt):
        require_extra("fowt_tune_interrupted_pkg", "plots", "figures")


def test_an_import_error_without_ctrl_c_is_the_extra_line(monkeypatch, tmp_path):
    _install(monkeypatch, tmp_path, "fowt_tune_broken_pkg",
             "try:\n    raise ValueError('bad')\nexcept ValueError:\n"
             "    raise ImportError('cannot import a helper')\n")
    with pytest.raises(InputError, match="'plots' extra"):
        require_extra("fowt_tune_broken_pkg", "plots", "figures")
