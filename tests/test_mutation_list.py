"""The mutation check's list stays in step with the sources (tools/mutate.py).

Running the mutants takes about half an hour and is done by hand before an issue that
touches physics is closed; this test only keeps the list from rotting: every mutant's
snippet occurs exactly once in its file, changes it, and names test files that exist.
"""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _mutate_module():
    spec = importlib.util.spec_from_file_location("ct_mutate", ROOT / "tools" / "mutate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_mutant_applies_once_and_names_existing_tests():
    mutate = _mutate_module()
    assert len(mutate.MUTANTS) >= 25
    ids = [m.id for m in mutate.MUTANTS]
    assert len(ids) == len(set(ids))
    for m in mutate.MUTANTS:
        text = (ROOT / m.path).read_text(encoding="utf-8")
        assert text.count(m.find) == 1, (m.id, text.count(m.find))
        assert m.find != m.replace, m.id
        assert all((ROOT / t).exists() for t in m.tests), (m.id, m.tests)
