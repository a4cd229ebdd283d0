"""Dependency order of the Gauss-Seidel master."""
import pytest

from railfmu.cosim.master import _topological
from railfmu.errors import ScenarioError


def test_sources_step_before_their_consumers():
    order = _topological(["bogie", "quake", "track"], [("track", "bogie"), ("quake", "bogie")])
    assert order.index("track") < order.index("bogie") and order.index("quake") < order.index("bogie")
    assert _topological(["c", "b", "a"], [("a", "b"), ("b", "c")]) == ["a", "b", "c"]


def test_a_loop_asks_for_jacobi():
    with pytest.raises(ScenarioError, match=r"the connections form a loop through a, b: Gauss-Seidel needs a "
                                             r"dependency order; set scenario.algorithm = \"jacobi\""):
        _topological(["a", "b", "c"], [("a", "b"), ("b", "a")])
