"""``by_value``: a cache for frozen values that lets only unhashable arguments through."""

import numpy as np
import pytest

from viewer.render.memo import by_value, readonly


def test_equal_values_share_one_result_and_lists_are_computed_afresh():
    calls = []

    @by_value()
    def scaled(values, factor=1.0):
        calls.append(values)
        out = np.asarray(values, float) * factor
        readonly(out)
        return out

    a = scaled((1.0, 2.0), factor=2.0)
    assert scaled((1.0, 2.0), factor=2.0) is a  # the cached array itself
    assert len(calls) == 1
    b = scaled([1.0, 2.0], factor=2.0)  # a list cannot key the cache: computed afresh
    assert b is not a and np.array_equal(a, b)
    assert len(calls) == 2
    assert scaled((1.0, 2.0), factor=[2.0]).tolist() == [2.0, 4.0]  # an unhashable keyword


def test_a_type_error_raised_by_the_function_reaches_the_caller():
    calls = []

    @by_value()
    def broken(n):
        calls.append(n)
        raise TypeError(f"inside the function: {n}")

    with pytest.raises(TypeError, match="inside the function: 3"):
        broken(3)
    assert calls == [3]  # raised once, not hidden by a second, uncached call
    with pytest.raises(TypeError, match="inside the function"):
        broken([3])  # unhashable: computed afresh, and its own error still propagates
    assert calls == [3, [3]]
