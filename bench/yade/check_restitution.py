# Yade script: check the contact mapping of clump_hopper.py on single head-on impacts (no gravity).
#
#   yade -n -x check_restitution.py [MASS_KG]
#
# This uses the same ViscElMat materials as clump_hopper.py: kn, ks, cn and cs given explicitly, in series per
# pair. The test bodies are two spheres with that mass (default 6.4648 g, the CLS1 body) and a floor facet.
# It prints the measured restitution (rebound / impact normal speed), the contact duration, and the peak
# overlap, against the targets e = 0.7 and t_c = pi / sqrt(k/m_eff - (c/2m_eff)^2).
# Yade's law never pulls (the normal force is clamped at 0), so the measured e sits slightly above the target.
import math
import sys

from yade import O, utils
from yade.wrapper import (Bo1_Facet_Aabb, Bo1_Sphere_Aabb, ForceResetter, Ig2_Facet_Sphere_ScGeom,
                          Ig2_Sphere_Sphere_ScGeom, InsertionSortCollider, InteractionLoop,
                          Ip2_ViscElMat_ViscElMat_ViscElPhys, Law2_ScGeom_ViscElPhys_Basic, NewtonIntegrator,
                          ViscElMat)
from yade.minieigenHP import Vector3

mass = float(sys.argv[1]) if len(sys.argv) > 1 else 6.4648e-3
kn, kt, e, mu, r = 1e5, 1e5 * 2.0 / 7.0, 0.7, 0.3, 0.0125
le = math.log(e)
zeta = -le / math.sqrt(math.pi ** 2 + le * le)
c_pp = 2 * zeta * math.sqrt(kn * mass / 2)
c_pw = 2 * zeta * math.sqrt(kn * mass)


def partner(t, own):
    return 1.0 / (1.0 / t - 1.0 / own)


rho = mass / (4.0 / 3.0 * math.pi * r ** 3)
dt = 1e-6
v0 = 1.0


def run(case):
    O.resetThisScene()
    O.dt = dt
    O.materials.append(ViscElMat(kn=2 * kn, ks=2 * kt, cn=2 * c_pp, cs=0.0, density=rho, frictionAngle=math.atan(mu)))
    O.materials.append(ViscElMat(kn=partner(kn, 2 * kn), ks=partner(kt, 2 * kt), cn=partner(c_pw, 2 * c_pp), cs=0.0,
                                 density=rho, frictionAngle=math.atan(mu)))
    if case == "pw":
        O.bodies.append(utils.facet([(-1, -1, 0), (1, -1, 0), (0, 1, 0)], material=1, fixed=True))
        b = O.bodies.append(utils.sphere((0, 0, r + 1e-4), r, material=0))
        O.bodies[b].state.vel = Vector3(0, 0, -v0)
        ids, meff, c = [b], mass, c_pw
    else:
        b1 = O.bodies.append(utils.sphere((0, 0, 0), r, material=0))
        b2 = O.bodies.append(utils.sphere((2 * r + 1e-4, 0, 0), r, material=0))
        O.bodies[b1].state.vel = Vector3(v0 / 2, 0, 0)
        O.bodies[b2].state.vel = Vector3(-v0 / 2, 0, 0)
        ids, meff, c = [b1, b2], mass / 2, c_pp
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()], verletDist=1e-4),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()],
                                 [Ip2_ViscElMat_ViscElMat_ViscElPhys()], [Law2_ScGeom_ViscElPhys_Basic()]),
                 NewtonIntegrator(damping=0.0, gravity=(0, 0, 0))]
    t_in = t_out = None
    peak = 0.0
    kn_seen = None
    for _ in range(20000):
        O.step()
        n = O.interactions.countReal()
        if n and t_in is None:
            t_in = O.time
            i = [i for i in O.interactions if i.isReal][0]
            kn_seen, cn_seen = i.phys.kn, i.phys.cn
        for i in O.interactions:
            if i.isReal:
                peak = max(peak, i.geom.penetrationDepth)
        if t_in is not None and n == 0:
            t_out = O.time
            break
    if case == "pw":
        vout = O.bodies[ids[0]].state.vel[2]
    else:
        vout = O.bodies[ids[1]].state.vel[0] - O.bodies[ids[0]].state.vel[0]
    w0 = math.sqrt(kn / meff)
    beta = c / (2 * meff)
    tc = math.pi / math.sqrt(w0 * w0 - beta * beta)
    print("check_restitution %s mass_g=%.5g kn_contact=%.6g cn_contact=%.6g e_measured=%.4f e_target=%.3f "
          "t_contact=%.4g t_contact_target=%.4g peak_overlap_mm=%.4f"
          % (case, 1e3 * mass, kn_seen, cn_seen, abs(vout) / v0, e, (t_out or float("nan")) - t_in, tc, 1e3 * peak))


run("pw")
run("pp")
