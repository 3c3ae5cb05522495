#!/usr/bin/env python3
"""Prints the constants of src/qc/trig_dd.hpp: pi/64 as three doubles, 64/pi,
the Taylor coefficients of sin, cos and atan, sin(k pi/64) for k = 0..32 and
atan(k/64) for k = 0..64 as the double-double nearest each (hi + lo), pi/2 and
pi, from mpmath at 400 bits. tests/src/test_trig_dd.cpp checks the tables
against __float128 sinq and atanq.

Usage: python3 scripts/trig_dd_table.py  (needs python3-mpmath)
"""
import mpmath as mp

mp.mp.prec = 400


def split(v):
    hi = float(v)
    return hi, float(v - mp.mpf(hi))


step = mp.pi / 64
p1 = float(step)
p2 = float(step - p1)
p3 = float(step - p1 - p2)
print(f"P1 = {p1.hex()}, P2 = {p2.hex()}, P3 = {p3.hex()}, inv_step = {float(1 / step).hex()}")
s1h, s1l = split(mp.mpf(-1) / 6)
print(f"S1h = {s1h.hex()}, S1l = {s1l.hex()}")
for name, i in [("S2", 5), ("S3", 7), ("S4", 9)]:
    print(f"{name} = {float(mp.mpf((-1) ** (i // 2)) / mp.factorial(i)).hex()}")
for name, i in [("C2", 4), ("C3", 6), ("C4", 8), ("C5", 10)]:
    print(f"{name} = {float(mp.mpf((-1) ** (i // 2)) / mp.factorial(i)).hex()}")
for k in range(33):
    # sin(pi/2) = 1 exactly, which mp.sin at 400 bits gives to within 2^-400.
    hi, lo = split(mp.sin(k * step)) if k < 32 else (1.0, 0.0)
    print(f"    {{{hi.hex()}, {lo.hex()}}},")
a1h, a1l = split(mp.mpf(-1) / 3)
print(f"A1h = {a1h.hex()}, A1l = {a1l.hex()}")
for name, i in [("A2", 5), ("A3", 7), ("A4", 9), ("A5", 11)]:
    print(f"{name} = {float(mp.mpf((-1) ** (i // 2)) / i).hex()}")
for k in range(65):
    hi, lo = split(mp.atan(mp.mpf(k) / 64))
    print(f"    {{{hi.hex()}, {lo.hex()}}},")
for name, v in [("pio2", mp.pi / 2), ("pi", mp.pi)]:
    hi, lo = split(v)
    print(f"{name}_h = {hi.hex()}, {name}_l = {lo.hex()}")
