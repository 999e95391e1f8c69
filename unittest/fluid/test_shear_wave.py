"""Shear-wave decay against the lattice dispersion relation of BGK,
rate = nu k^2 [1 + tau (1 - tau) k^2 / 3] (lattice units), within 0.1%.

Run in physical units (units micro, plasma viscosity) so the test also checks the mapping from
viscosity, density, dx and timestep to tau. The leading term alone is off by 0.2-1% at these
wavelengths, so the tolerance resolves the lattice correction."""
import numpy as np
from lbtest import Checks, parse_args, read_vti, run_lammps

a = parse_args()
ck = Checks()
mu, rho, dx, L = 1.2, 1.0, 1.0 / 3.0, 32    # cP, g/cm^3, um in units micro
every = 20


def decay_rate(tag, dt, mu, rho, steps):
    """Run a shear wave (mode 1 along y) for `steps` steps and fit its amplitude's decay rate,
    per step, after the first three outputs (where the missing non-equilibrium part relaxes)."""
    run_lammps(a.lmp, a.workdir, f"""units micro
atom_style atomic
boundary p p p
comm_modify cutoff 1.0
region box block 0 {2*dx} 0 {L*dx} 0 {2*dx}
create_box 1 box
mass 1 1.0
timestep {dt:.17g}
fix fl all bloodlb/fluid dx {dx:.17g} viscosity {mu} density {rho} init wave 0.001 1 vtk {every} {tag}
thermo 0
run {steps}
""", tag)
    k, y = 2 * np.pi / L, np.arange(L) + 0.5
    t, amp = [], []
    for s in range(every, steps + 1, every):
        ux = read_vti(f"{a.workdir}/{tag}.{s}.vti")["velocity"][0, :, 0, 0]
        amp.append(2.0 / L * np.sum(ux * np.sin(k * y)))
        t.append(s)
    t, amp = np.array(t), np.array(amp)
    keep = t >= 3 * every
    return -np.polyfit(t[keep], np.log(amp[keep]), 1)[0]


for tau in (0.6, 0.8, 1.5):
    dt = (tau - 0.5) / 3.0 * dx * dx * rho / mu    # the timestep that should give this tau
    nu_lat = (tau - 0.5) / 3.0
    k = 2 * np.pi / L
    steps = int(3.0 / (nu_lat * k * k))    # three e-foldings
    steps -= steps % every
    slope = decay_rate(f"tau{tau}", dt, mu, rho, steps)
    theory = nu_lat * k * k * (1 + tau * (1 - tau) * k * k / 3)
    lead = nu_lat * k * k
    rel = abs(slope - theory) / theory
    print(f"tau={tau}: measured {slope:.8e}/step, dispersion formula {theory:.8e}, "
          f"leading order {lead:.8e}; relative difference {rel:.2e}")
    ck.check(rel < 1e-3, f"tau={tau}: decay rate within 0.1% of the lattice dispersion ({rel:.1e})")


# The mapping from physical units, checked on its own: runs given a round timestep and a
# viscosity and density in units micro (mu in cP = pg/(um us), rho in g/cm^3 = pg/um^3), against
# the decay rate worked out by hand from those numbers alone: nu = mu/rho, k = 2 pi/(L dx),
# amplitude ~ exp(-nu k^2 t) with BGK's lattice factor, whose tau = 1/2 + 3 nu dt/dx^2 is again
# computed here from mu, rho, dx and dt (not from the code's formula for dt above).
for mu_p, rho_p, dt_p in ((1.2, 1.0, 0.02), (3.5, 1.05, 0.01)):
    nu = mu_p / rho_p                      # um^2/us
    k_phys = 2 * np.pi / (L * dx)          # 1/um
    tau_hand = 0.5 + 3 * nu * dt_p / dx**2
    kl2 = (k_phys * dx) ** 2
    rate_hand = nu * k_phys**2 * (1 + tau_hand * (1 - tau_hand) * kl2 / 3)    # 1/us
    steps = int(3.0 / (rate_hand * dt_p))
    steps -= steps % every
    rate = decay_rate(f"phys{mu_p}_{rho_p}", dt_p, mu_p, rho_p, steps) / dt_p    # 1/us
    rel = abs(rate / rate_hand - 1)
    print(f"mu={mu_p} cP, rho={rho_p} g/cm^3, dt={dt_p} us (tau {tau_hand:.4f} by hand): measured "
          f"{rate:.8e}/us, by hand {rate_hand:.8e}/us (nu k^2 alone {nu * k_phys**2:.8e})")
    ck.check(rel < 1e-3, f"mu={mu_p}, rho={rho_p}, dt={dt_p}: decay rate in physical time within "
             f"0.1% of nu k^2 from mu/rho by hand ({rel:.1e})")
ck.finish()
