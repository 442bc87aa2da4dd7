"""An independent ChaCha20 (RFC 8439 section 2.3 block function, with the original
64-bit counter / 64-bit stream layout that rand_chacha uses), to recompute a sweep's
draws outside prp3."""

from __future__ import annotations

MASK = 0xFFFFFFFF


def _rotl(v: int, c: int) -> int:
    return ((v << c) & MASK) | (v >> (32 - c))


def _quarter(s: list[int], a: int, b: int, c: int, d: int) -> None:
    s[a] = (s[a] + s[b]) & MASK
    s[d] = _rotl(s[d] ^ s[a], 16)
    s[c] = (s[c] + s[d]) & MASK
    s[b] = _rotl(s[b] ^ s[c], 12)
    s[a] = (s[a] + s[b]) & MASK
    s[d] = _rotl(s[d] ^ s[a], 8)
    s[c] = (s[c] + s[d]) & MASK
    s[b] = _rotl(s[b] ^ s[c], 7)


def block(key: bytes, counter: int, stream: int) -> list[int]:
    """The 16 output words of one block."""
    consts = [0x61707865, 0x3320646E, 0x79622D32, 0x6B206574]
    k = [int.from_bytes(key[4 * i : 4 * i + 4], "little") for i in range(8)]
    state = consts + k + [counter & MASK, counter >> 32, stream & MASK, stream >> 32]
    s = list(state)
    for _ in range(10):
        _quarter(s, 0, 4, 8, 12)
        _quarter(s, 1, 5, 9, 13)
        _quarter(s, 2, 6, 10, 14)
        _quarter(s, 3, 7, 11, 15)
        _quarter(s, 0, 5, 10, 15)
        _quarter(s, 1, 6, 11, 12)
        _quarter(s, 2, 7, 8, 13)
        _quarter(s, 3, 4, 9, 14)
    return [(x + y) & MASK for x, y in zip(s, state)]


def words(seed: int, stream: int, n: int) -> list[int]:
    """The first ``n`` 64-bit words of sample ``stream`` of a sweep seeded ``seed``."""
    key = seed.to_bytes(8, "little") + bytes(24)
    out: list[int] = []
    counter = 0
    while len(out) < n:
        w = block(key, counter, stream)
        out.extend(w[2 * i] | (w[2 * i + 1] << 32) for i in range(8))
        counter += 1
    return out[:n]


def open01(word: int) -> float:
    """prp3's map of a word to (0, 1)."""
    return ((word >> 12) + 0.5) * 2.0**-52
