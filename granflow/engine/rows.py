"""Row copies and fills as plain loops (njit).

numba compiles a slice assignment such as ``a[k, :] = b[m, :]`` through its generic
broadcasting machinery, which costs seconds of compile time per array type; these loops do
the same work and compile in milliseconds.
"""
from __future__ import annotations

from numba import njit


@njit(cache=True)
def copy_row(dst, k, src, m):
    """dst[k, :] = src[m, :]"""
    for c in range(dst.shape[1]):
        dst[k, c] = src[m, c]


@njit(cache=True)
def set_row(dst, k, vec):
    """dst[k, :] = vec"""
    for c in range(dst.shape[1]):
        dst[k, c] = vec[c]


@njit(cache=True)
def fill_row(dst, k, value):
    """dst[k, :] = value"""
    for c in range(dst.shape[1]):
        dst[k, c] = value


@njit(cache=True)
def fill_2d(dst, value):
    """dst[:, :] = value"""
    for k in range(dst.shape[0]):
        for c in range(dst.shape[1]):
            dst[k, c] = value


@njit(cache=True)
def fill_1d(dst, n, value):
    """dst[:n] = value"""
    for k in range(n):
        dst[k] = value
