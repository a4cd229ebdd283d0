"""Bogie12's suspension product over the non-zero entries only: the same numbers, to the bit, as the dense one.

The compiled ``suspension_loads`` sums each row of ``-K q - C qd`` over the entries the record lists
(``suspension_pattern``); the reference here is the definition itself, summed over all 12 columns of each row
in column order in plain Python floats (the order the dense loop used): a zero entry adds an exact 0 to a
finite partial sum, so the two agree bit for bit.
"""
from __future__ import annotations

import numpy as np
import pytest

from railfmu import jit as railfmu_jit
from railfmu.models import bogie12 as b12
from railfmu.parameters import get_parameter_set

jit = pytest.mark.skipif(not railfmu_jit.AVAILABLE, reason="numba is not installed (or RAILFMU_JIT=0)")


def _dense(K, C, q0k, q, qd, kap):
    Q = []
    for i in range(12):
        s1 = 0.0
        s2 = 0.0
        for j in range(12):
            s1 += float(K[i, j]) * float(q[j])
            s2 += float(C[i, j]) * float(qd[j])
        Q.append(-s1 - s2)
    if kap != 0.0:
        Q = [Q[i] + kap * float(q0k[i]) for i in range(12)]
    return np.array(Q)


def _models():
    cooperrider_like = get_parameter_set("cheng2012").with_overrides({"h_sy_t": 0.3, "h_sy_c": -0.2}, source="test")
    return [b12.Bogie12(), b12.Bogie12(car_body_load="port"), b12.Bogie12(cooperrider_like),
            b12.Bogie12(yaw_curvature="paper")]


@pytest.mark.parametrize("i", range(4))
def test_the_pattern_holds_every_non_zero_entry_of_K_and_C_and_nothing_else(i):
    m = _models()[i]
    row = m._row
    for M, p, c, v in ((m.K, row.sus_kp, row.sus_kc, row.sus_kv), (m.C, row.sus_cp, row.sus_cc, row.sus_cv)):
        R = np.zeros((12, 12))
        for r in range(12):
            for k in range(p[r], p[r + 1]):
                R[r, c[k]] = v[k]
        assert np.array_equal(R, M)
        assert p[12] == np.count_nonzero(M)
    # Cheng's bogie: 38 stiffness and 16 damping entries of the 288
    if i == 0:
        assert (row.sus_kp[12], row.sus_cp[12]) == (38, 16)


@jit
@pytest.mark.parametrize("i", range(4))
def test_the_sparse_product_equals_the_dense_sum_bit_for_bit(i):
    m = _models()[i]
    prm, mats = m._fast
    K, C, q0k = mats[0], mats[1], mats[2]
    rng = np.random.default_rng(20 + i)
    for kap in (0.0, 1.0 / 6250.0, -1.0 / 300.0):
        for _ in range(20):
            q = rng.normal(size=12) * 4e-3
            qd = rng.normal(size=12) * 4e-2
            q[rng.integers(12)] = -0.0          # signed zeros in the state change nothing either
            Q = np.empty(12)
            b12.suspension_loads(prm[0], K, C, q0k, q, qd, kap, Q)
            ref = _dense(K, C, q0k, q, qd, kap)
            assert np.array_equal(Q, ref), np.max(np.abs(Q - ref))


def test_an_index_table_of_a_record_is_unsigned_and_refuses_a_negative_index():
    rec = railfmu_jit.RecordType("T", (("n", int), ("idx", (int, 4)), ("v", (float, 4))))
    row = rec.row(dict(n=2, idx=(3, 1), v=(0.5,)))
    assert row.idx == (3, 1, 0, 0) and row.v == (0.5, 0.0, 0.0, 0.0)
    packed = rec.pack(row)
    assert packed.dtype["idx"].base == np.uint64 and packed[0]["idx"].tolist() == [3, 1, 0, 0]
    with pytest.raises(OverflowError):
        rec.pack(rec.row(dict(n=1, idx=(-1,), v=())))
