#!/usr/bin/env python3
"""An independent implementation of the single-track model of Ghandriz et al. (2020).

T. Ghandriz, B. Jacobson, P. Nilsson, L. Laine, N. Fröjd, "Computationally efficient
nonlinear one- and two-track models for multitrailer road vehicles", IEEE Access, 2020.

The source publishes its model as MATLAB code that generates the equations symbolically
(Lagrange's equations in quasi-velocities). This script does not use that code: it writes the
same model down again, by Kane's method (each unit's centre-of-gravity acceleration as a
linear function of the generalised accelerations, projected onto the generalised
coordinates), with the force laws the source states:

* four rigid units in a chain, one lumped (single-track) axle per axle position, the
  tyres at the unit's centreline;
* linear tyres: F_y = -n_w C v_y / |v_x| sqrt(1 - (F_x / (mu F_z0))^2), with v_x, v_y the
  contact velocity in the wheel frame, C the cornering stiffness of one wheel, n_w the wheel
  count, F_z0 the axle's static load as listed (no load transfer), mu = 1;
* the drive force on the tractor's second axle only, F_x = (v_ref - v_x) * sum(m) (a
  proportional speed law, gain 1/s), v_x the tractor's forward speed; no other axle force;
* aerodynamic drag 0.5 * 9.984 N/(m/s)^2 * v_x^2 along the tractor's axis at its first axle;
* no rolling resistance, no grade, no relaxation, no wheel spin;
* the steer angle of the tractor's first axle: 0.2 rad sin(2 pi t / 20), either as a smooth
  function (--input smooth) or as the source's simulation feeds it (--input sampled: the
  100 Hz reference sampled and held, one sample late, zero in the first 10 ms).

It integrates 60 s at 30 km/h from straight running and writes, every 0.5 s, the tractor's
centre-of-gravity position, every unit's yaw angle and yaw rate and the three articulation
angles (front unit's yaw minus the next unit's, the source's sign). The roadtrain test
`ghandriz_source` compares the `ghandriz-a-double` preset against the smooth-input file.

Needs numpy and scipy. Usage: python3 tools/ghandriz_source_model.py --input smooth OUT.csv
"""

import argparse
import math

import numpy as np
from scipy.integrate import solve_ivp

MASS = np.array([10250.0, 22000.0, 3700.0, 24300.0])  # kg
YAW_INERTIA = 1.0e5 * np.array([0.467116, 1.629069, 0.070802, 3.089547])  # kg m^2
# Coupling stations relative to each unit's CoG, forward positive (front, rear) [m].
COUPLING = [(0.0, -2.2008), (5.1313, -5.3187), (3.8999, -0.4001), (5.4222, 0.0)]
# Axles: (unit, station relative to CoG [m], wheels, cornering stiffness of one wheel
# [N/rad], static axle load [N], steered by the driver, driven).
AXLES = [
    (0, 1.4992, 2, 0.167665e6, 0.68867e5, True, False),
    (0, -2.5858, 8, 0.108188e6, 0.95829e5, False, True),
    (1, -2.5687, 6, 0.474479e6, 1.55474e5, False, False),
    (2, 0.5499, 2, 0.494192e6, 0.53410e5, False, False),
    (2, -1.4501, 2, 1.50e6, 0.53410e5, False, False),
    (3, -2.4778, 6, 0.142017e6, 1.64063e5, False, False),
]
DRAG = 9.984  # rho C_d A [N/(m/s)^2]; the force is half of it times v^2
SPEED = 30.0 / 3.6  # m/s
STEER_AMPLITUDE = 0.2  # rad
STEER_FREQUENCY = 1.0 / 20.0  # Hz
SAMPLE_RATE = 100.0  # Hz, the source's input sampling
DURATION = 60.0  # s
OUTPUT_INTERVAL = 0.5  # s
N = 4


def steer_smooth(t):
    return STEER_AMPLITUDE * math.sin(2.0 * math.pi * STEER_FREQUENCY * t)


def steer_sampled(t):
    # Sample k (0-based) of the reference is taken at k / rate; at time t the source uses
    # sample floor(t rate) - 1, and 0 before the first sample period ends.
    k = math.floor(t * SAMPLE_RATE)
    if k < 1:
        return 0.0
    return steer_smooth((k - 1) / SAMPLE_RATE)


def e(a):
    return np.array([math.cos(a), math.sin(a)])


def n(a):
    return np.array([-math.sin(a), math.cos(a)])


def kinematics(q, qd):
    """CoG positions, velocities, Jacobians (2 x 6) and velocity-product accelerations of
    every unit; q = (X, Y, psi_1..psi_4) with (X, Y) the tractor's CoG."""
    psi = q[2:]
    psid = qd[2:]
    pos, jac, bias = [], [], []
    p = q[:2].copy()
    j = np.zeros((2, 6))
    j[0, 0] = 1.0
    j[1, 1] = 1.0
    c = np.zeros(2)
    pos.append(p.copy())
    jac.append(j.copy())
    bias.append(c.copy())
    for k in range(N - 1):
        a = COUPLING[k][1]  # rear coupling of unit k
        b = COUPLING[k + 1][0]  # front coupling of unit k+1
        p = p + a * e(psi[k]) - b * e(psi[k + 1])
        j = j.copy()
        j[:, 2 + k] += a * n(psi[k])
        j[:, 3 + k] -= b * n(psi[k + 1])
        c = c - a * psid[k] ** 2 * e(psi[k]) + b * psid[k + 1] ** 2 * e(psi[k + 1])
        pos.append(p.copy())
        jac.append(j.copy())
        bias.append(c.copy())
    return pos, jac, bias


def rhs_factory(steer):
    total_mass = MASS.sum()

    def rhs(t, y):
        q, qd = y[:6], y[6:]
        psi = q[2:]
        pos, jac, bias = kinematics(q, qd)
        vx = e(psi[0]) @ qd[:2]  # tractor forward speed (CoG, tractor frame)
        fx_drive = (SPEED - vx) * total_mass
        delta = steer(t)
        mass_matrix = np.zeros((6, 6))
        force = np.zeros(6)
        for i in range(N):
            mass_matrix += MASS[i] * jac[i].T @ jac[i]
            mass_matrix[2 + i, 2 + i] += YAW_INERTIA[i]
            force -= MASS[i] * jac[i].T @ bias[i]
        for unit, x, wheels, stiffness, load, steered, driven in AXLES:
            jp = jac[unit].copy()
            jp[:, 2 + unit] += x * n(psi[unit])
            v = jp @ qd
            heading = psi[unit] + (delta if steered else 0.0)
            vxw, vyw = e(heading) @ v, n(heading) @ v
            fxw = fx_drive if driven else 0.0
            reserve = max(0.0, 1.0 - (fxw / load) ** 2)
            fyw = -math.sqrt(reserve) * stiffness * wheels * vyw / abs(vxw)
            f = fxw * e(heading) + fyw * n(heading)
            force += jp.T @ f
        # Drag along the tractor's axis at its first axle.
        jp = jac[0].copy()
        jp[:, 2] += AXLES[0][1] * n(psi[0])
        force += jp.T @ (-0.5 * DRAG * vx * abs(vx) * e(psi[0]))
        qdd = np.linalg.solve(mass_matrix, force)
        return np.concatenate([qd, qdd])

    return rhs


def simulate(kind):
    steer = steer_smooth if kind == "smooth" else steer_sampled
    rhs = rhs_factory(steer)
    y0 = np.zeros(12)
    y0[6] = SPEED
    out_t = np.round(np.arange(0.0, DURATION + 1e-9, OUTPUT_INTERVAL), 10)
    if kind == "smooth":
        sol = solve_ivp(rhs, (0.0, DURATION), y0, method="DOP853", t_eval=out_t,
                        rtol=1e-12, atol=1e-12)
        return out_t, sol.y.T
    # Sampled input: integrate sample period by sample period (the steer is constant on
    # each), so the jumps fall on step boundaries.
    rows = [y0.copy()]
    y = y0.copy()
    periods = int(round(DURATION * SAMPLE_RATE))
    for k in range(periods):
        t0, t1 = k / SAMPLE_RATE, (k + 1) / SAMPLE_RATE
        tm = 0.5 * (t0 + t1)
        held = steer(tm)
        sol = solve_ivp(lambda t, s: rhs_factory(lambda _t: held)(t, s), (t0, t1), y,
                        method="DOP853", rtol=1e-12, atol=1e-12)
        y = sol.y[:, -1]
        if (k + 1) % int(round(OUTPUT_INTERVAL * SAMPLE_RATE)) == 0:
            rows.append(y.copy())
    return out_t, np.array(rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--input", choices=["smooth", "sampled"], default="smooth")
    parser.add_argument("out")
    args = parser.parse_args()
    t, y = simulate(args.input)
    header = ["t_s", "x_m", "y_m"]
    header += [f"yaw{i}_rad" for i in range(N)]
    header += [f"yaw_rate{i}_rad_s" for i in range(N)]
    header += [f"articulation{j}_rad" for j in range(1, N)]
    header += ["vx_m_s", "vy_m_s"]
    with open(args.out, "w") as f:
        f.write(",".join(header) + "\n")
        for tk, s in zip(t, y):
            q, qd = s[:6], s[6:]
            psi, psid = q[2:], qd[2:]
            vx, vy = e(psi[0]) @ qd[:2], n(psi[0]) @ qd[:2]
            row = [tk, q[0], q[1], *psi, *psid]
            row += [psi[j - 1] - psi[j] for j in range(1, N)]
            row += [vx, vy]
            f.write(",".join(f"{float(v):.12g}" for v in row) + "\n")


if __name__ == "__main__":
    main()
