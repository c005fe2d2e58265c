"""The shared list of LTI fixture systems (used by every tools/gen_lti_*.py generator).

Each entry: name -> {"tf": {"num", "den"}} or {"ss": {"a","b","c","d"}}, plus "ts" (None = continuous) and
"kind" (a few words). Random systems are drawn with a fixed numpy seed so the list is reproducible.
"""
import numpy as np


def actuator_7():
    La, Ra, Damp, J, Ke, Kt = 6.4e-3, 2.2, 8e-5, 5.3e-5, 0.121, 0.121
    Km, Ks, lead, Ml, Ms, Cs = 1e7, 1.8e5, 2.4e-3, 2000.0, 2.0, 1.2e3
    h = lead / (2 * np.pi)
    A = [[-Ra / La, -Ke / La, 0, 0, 0, 0, 0],
         [Kt / J, -Damp / J, -h**2 * Km / J, 0, h * Km / J, 0, 0],
         [0, 1, 0, 0, 0, 0, 0],
         [0, 0, h * Km / Ms, -Cs / Ms, -(Ks + Km) / Ms, Cs / Ms, Ks / Ms],
         [0, 0, 0, 1, 0, 0, 0],
         [0, 0, 0, Cs / Ml, Ks / Ml, -Cs / Ml, -Ks / Ml],
         [0, 0, 0, 0, 0, 1, 0]]
    B = [[1 / La], [0], [0], [0], [0], [0], [0]]
    C = [[0, 0, 0, 0, 0, 0, 1]]
    return {"ss": {"a": A, "b": B, "c": C, "d": [[0.0]]}}


def actuator_5():
    La, Ra, Damp, J, Ke, Kt = 6.4e-3, 2.2, 8e-5, 5.3e-5, 0.121, 0.121
    Ks, lead, Ml, Cs = 1.8e5, 2.4e-3, 2000.0, 1.2e3
    h = lead / (2 * np.pi)
    A = [[-Ra / La, 0, -Ke / La, 0, 0],
         [0, 0, 1, 0, 0],
         [Kt / J, -h**2 * Ks / J, -(Damp + Cs * h**2) / J, Ks * h / J, Cs * h / J],
         [0, 0, 0, 0, 1],
         [0, Ks * h / Ml, Cs * h / Ml, -Ks / Ml, -Cs / Ml]]
    B = [[1 / La], [0], [0], [0], [0]]
    C = [[0, 0, 0, 1, 0]]
    return {"ss": {"a": A, "b": B, "c": C, "d": [[0.0]]}}


def random_stable_ss(rng, n, m, p, with_d=False):
    while True:
        A = rng.standard_normal((n, n))
        ev = np.linalg.eigvals(A)
        A = A - (np.max(ev.real) + 0.2 + rng.random()) * np.eye(n)
        if np.all(np.linalg.eigvals(A).real < -0.05):
            break
    B = rng.standard_normal((n, m))
    C = rng.standard_normal((p, n))
    D = rng.standard_normal((p, m)) if with_d else np.zeros((p, m))
    return {"ss": {"a": A.tolist(), "b": B.tolist(), "c": C.tolist(), "d": D.tolist()}}


def tf(num, den):
    return {"tf": {"num": list(map(float, num)), "den": list(map(float, den))}}


def systems():
    rng = np.random.default_rng(20261212)
    s = {}
    # The four thesis transfer functions (model-notes.md), as printed.
    s["tf051"] = tf([7670, -1187], [1, 0.12, 0.15, 2e-3, 8.2e-4, 7.5e-6]) | {"kind": "thesis, unstable as printed, NMP"}
    s["tf71"] = tf([1625, -1295], [1, 1.47, 2.3, 2.7, 0.95, 0.54, 0.04, 2.02e-4]) | {"kind": "thesis, NMP"}
    s["tf21_sys"] = tf([7.5e6, 4.6e6], [1, 0.75, 7.4e-8]) | {"kind": "thesis, near-integrator"}
    s["tf71_LA"] = tf([7821, -226.5], [1, 0.6, 0.28, 0.08, 0.02, 0.002, 9e-6, 1.5e-6]) | {"kind": "thesis, unstable as printed"}
    s["actuator7"] = actuator_7() | {"kind": "thesis actuator, script B.1, rigid-body pole at 0"}
    s["actuator5"] = actuator_5() | {"kind": "thesis reduced actuator, script B.1"}
    # Classic SISO cases.
    s["lag1"] = tf([2], [1, 1]) | {"kind": "first order"}
    s["third_order_lag"] = tf([1], [1, 3, 3, 1]) | {"kind": "1/(s+1)^3"}
    s["second_order_light"] = tf([1], [1, 0.04, 1]) | {"kind": "lightly damped, zeta 0.02"}
    s["second_order_z05"] = tf([4], [1, 2, 4]) | {"kind": "zeta 0.5"}
    s["nmp2"] = tf([-1, 1], [1, 3, 2]) | {"kind": "non-minimum phase"}
    s["nmp_cl"] = tf([-2, 1], [1, 4, 6, 4]) | {"kind": "non-minimum phase, 3rd order"}
    s["unstable1"] = tf([1], [1, -1]) | {"kind": "unstable"}
    s["unstable2"] = tf([1, 2], [1, -0.5, 2]) | {"kind": "unstable complex pair"}
    s["near_integrator"] = tf([1], [1, 1e-4]) | {"kind": "near integrator"}
    s["integrator_lag"] = tf([1], [1, 2, 0]) | {"kind": "integrator times lag"}
    s["biproper"] = tf([2, 3, 1], [1, 4, 5]) | {"kind": "D != 0"}
    s["lead"] = tf([10, 10], [1, 100]) | {"kind": "lead network, D != 0"}
    s["resonant4"] = tf([1, 0.5, 4], [1, 0.2, 5.01, 0.5, 4]) | {"kind": "two resonances"}
    s["high_order6"] = tf([1, 2, 3], [1, 6, 15, 20, 15, 6, 1]) | {"kind": "6th order multiple pole"}
    s["disc_lag"] = tf([0.1813], [1, -0.8187]) | {"kind": "discrete first order", "ts": 0.1}
    s["disc_osc"] = tf([0.02, 0.018], [1, -1.7, 0.74]) | {"kind": "discrete second order", "ts": 0.05}
    # Random state space.
    for i, (n, m, p, d) in enumerate([(3, 1, 1, False), (4, 1, 1, True), (5, 1, 1, False), (6, 1, 1, False),
                                      (3, 2, 2, False), (4, 2, 3, True), (5, 3, 2, False), (6, 2, 2, True)]):
        s[f"rand_ss_{i}_{n}x{m}x{p}"] = random_stable_ss(rng, n, m, p, d) | {"kind": f"random stable {n} states {m} in {p} out"}
    # An unstable MIMO one.
    A = [[0.5, 1, 0], [0, -1, 2], [0, 0, -3]]
    s["unstable_mimo"] = {"ss": {"a": A, "b": [[1, 0], [0, 1], [1, 1]], "c": [[1, 0, 0], [0, 0, 1]], "d": [[0, 0], [0, 0]]},
                          "kind": "unstable MIMO"}
    for v in s.values():
        v.setdefault("ts", None)
    return s


if __name__ == "__main__":
    import json
    print(json.dumps({k: v["kind"] for k, v in systems().items()}, indent=1))
    print(len(systems()), "systems")
