#!/usr/bin/env python3
"""Energy and enstrophy of SPlisHSPlasH's micropolar model (MicropolarModel_Bender2017) on a hysph bench scene,
and the same enstrophy measure on hysph's own frames, for docs/turbulence.md.

Usage: micropolar.py run SPEC.json WORKDIR [--end T] [--fps F] [--transfer NU_T] [--threads N]
           Runs SPEC (a `hysph bench --peer` spec, e.g. out/bench/peer/spec.json) in SPlisHSPlasH with its
           micropolar model at ν_t = NU_T (0: no turbulence model) and its defaults for the rest
           (inverse microinertia 0.5, i.e. Θ = 2; angular XSPH coefficient viscosityOmega 0.1), and writes
           WORKDIR/samples.csv: one row at the first step at or after each frame time.
       micropolar.py frames SIM_DIR OUT.csv
           The same measure on hysph's frames (SIM_DIR/frame_*.ply) and its frames.csv energies.

Columns: time, kinetic ½Σm|v|², rotational ½ΣmΘ|ω|², potential −Σm g·x, total (J), mass (kg) and enstrophy
Σ m|∇×v|² (1/s² kg) with ∇×v Eq. 29's difference curl over fluid neighbours only (SPlisHSPlasH's walls are volume
maps, not particles): (∇×v)_i = (1/m0)(1/ρ_i) Σ_j m_j (v_i − v_j) × ∇W_ij, cubic spline of support 4r, and
1/m0 hysph's lattice calibration (docs/turbulence.md, "Curls"), the same constant for both codes. Needs the PyPI
package pysplishsplash for `run` (pipeline/peers/setup.sh) and numpy.
"""

import csv
import glob
import json
import math
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import splishsplash  # noqa: E402  (the bench driver: scene mapping and the GL preload)

# SPlisHSPlasH's default angular XSPH coefficient of MicropolarModel_Bender2017.
VISCOSITY_OMEGA = 0.1
COLUMNS = ["time", "kinetic", "rotational", "potential", "total", "mass", "enstrophy"]


def cubic_factor(r2, h):
    """F with ∇W(x) = F x for the cubic spline of support h (hysph's and SPlisHSPlasH's kernel)."""
    q = np.sqrt(r2) / h
    sigma = 8.0 / (math.pi * h**3)
    dw = np.where(q <= 0.5, 18.0 * q * q - 12.0 * q, -6.0 * (1.0 - q) ** 2)
    dw = np.where(q < 1.0, dw, 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(q > 0, sigma * dw / (h * h * np.maximum(q, 1e-12)), 0.0)
    return f


def lattice_first_moment(r):
    """m0 = −⅓ V Σ_lattice F(|x|)|x|² on the rest lattice of spacing 2r, V = (2r)³ (hysph's calibration)."""
    h, d = 4.0 * r, 2.0 * r
    n = 2
    k = np.arange(-n, n + 1)
    x = np.stack(np.meshgrid(k, k, k, indexing="ij"), -1).reshape(-1, 3) * d
    r2 = (x * x).sum(1)
    return -(d**3) * (cubic_factor(r2, h) * r2).sum() / 3.0


def enstrophy(x, v, rho, m, r):
    """Σ_i m_i |(∇×v)_i|², the difference curl over fluid neighbours (module doc)."""
    h = 4.0 * r
    scale = 1.0 / lattice_first_moment(r)
    x = np.asarray(x, np.float64)
    v = np.asarray(v, np.float64)
    # Cells of size h: each particle's neighbours lie in the 27 cells around its own.
    cell = np.floor(x / h).astype(np.int64)
    cell -= cell.min(0)
    dims = cell.max(0) + 3
    key = ((cell[:, 0] + 1) * dims[1] + cell[:, 1] + 1) * dims[2] + cell[:, 2] + 1
    order = np.argsort(key, kind="stable")
    sorted_keys = key[order]
    curl = np.zeros_like(v)
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                nk = key + (dx * dims[1] + dy) * dims[2] + dz
                lo = np.searchsorted(sorted_keys, nk, "left")
                hi = np.searchsorted(sorted_keys, nk, "right")
                counts = hi - lo
                if counts.sum() == 0:
                    continue
                i = np.repeat(np.arange(len(x)), counts)
                first = np.repeat(lo - (np.cumsum(counts) - counts), counts)
                j = order[first + np.arange(counts.sum())]
                keep = i != j
                i, j = i[keep], j[keep]
                xij = x[i] - x[j]
                f = cubic_factor((xij * xij).sum(1), h)
                g = f[:, None] * xij
                c = np.cross(v[i] - v[j], g) * m[j][:, None]
                np.add.at(curl, i, c)
    curl *= (scale / rho)[:, None]
    return float((m * (curl * curl).sum(1)).sum())


def energies(x, v, w, m, theta, gravity):
    g = np.asarray(gravity, np.float64)
    kinetic = 0.5 * float((m * (v * v).sum(1)).sum())
    rotational = 0.5 * theta * float((m * (w * w).sum(1)).sum()) if w is not None else 0.0
    potential = -float((m * (x @ g)).sum())
    return kinetic, rotational, potential


def run_child(scene_path, work, samples_path, fps, theta, gravity, r, transfer, viscosity_omega):
    import pysplishsplash as sph

    base = sph.Exec.SimulatorBase()
    base.init(["splishsplash", "--no-gui", "--output-dir", os.path.join(work, "output"), scene_path], "hysph peer")
    gui = sph.GUI.Simulator_GUI_imgui(base)
    base.setGui(gui)
    rows = []
    state = {"next": 0.0, "reported": False}

    def sample():
        sim = sph.Simulation.getCurrent()
        fluid = sim.getFluidModel(0)
        t = sph.TimeManager.getCurrent().getTime()
        if t + 1e-9 < state["next"]:
            return
        n = fluid.numActiveParticles()
        x = np.array(fluid.getFieldBuffer("position"), dtype=np.float64)[:n]
        v = np.array(fluid.getFieldBuffer("velocity"), dtype=np.float64)[:n]
        rho = np.array(fluid.getFieldBuffer("density"), dtype=np.float64)[:n]
        m = np.array([fluid.getMass(i) for i in range(n)], dtype=np.float64)
        vort = fluid.getVorticityBase()
        w = None
        if vort is not None and "angular velocity" in [f.name for f in fluid.getFields()]:
            w = np.array(fluid.getFieldBuffer("angular velocity"), dtype=np.float64)[:n]
        if not state["reported"]:
            state["reported"] = True
            method = "none"
            if vort is not None:
                method = "%s (nu_t %g" % (vort.getMethodName(), vort.getValueFloat(vort.VORTICITY_COEFFICIENT))
                if w is not None:
                    method += ", inertiaInverse %g, viscosityOmega %g" % (
                        vort.getValueFloat(vort.INERTIA_INVERSE), vort.getValueFloat(vort.VISCOSITY_OMEGA))
                method += ")"
            if vort is not None:
                print("HYSPH_PEER parameters %s" % [vort.getName(k) for k in range(vort.numParameters())], flush=True)
            print("HYSPH_PEER vorticity %s, %d particles, mass %.6g kg each" % (method, n, m[0]), flush=True)
        k, rot, pot = energies(x, v, w, m, theta, gravity)
        rows.append([t, k, rot, pot, k + rot + pot, float(m.sum()), enstrophy(x, v, rho, m, r)])
        while state["next"] <= t + 1e-9:
            state["next"] += 1.0 / fps

    base.setTimeStepCB(sample)
    base.initSimulation()
    if transfer > 0:
        # The scene file's "vorticity" does not reach the model (it keeps its default 0.01): set ν_t, Θ⁻¹
        # and viscosityOmega on the created model before the first step.
        vort = sph.Simulation.getCurrent().getFluidModel(0).getVorticityBase()
        vort.setValueFloat(vort.VORTICITY_COEFFICIENT, transfer)
        vort.setValueFloat(vort.INERTIA_INVERSE, 1.0 / theta)
        vort.setValueFloat(vort.VISCOSITY_OMEGA, viscosity_omega)
    base.runSimulation()
    base.cleanup()
    with open(samples_path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(COLUMNS)
        out.writerows(rows)


def run(spec_path, work, end, fps, transfer, threads):
    with open(spec_path) as f:
        spec = json.load(f)
    spec["end_time"] = end
    spec["threads"] = threads
    work = os.path.abspath(work)
    os.makedirs(work, exist_ok=True)
    scene = splishsplash.scene_json(spec, splishsplash.unit_box_obj(work))
    inertia_inverse = 0.5
    if transfer > 0:
        # SPlisHSPlasH's Micropolar model (vorticityMethod 1) with its own defaults besides ν_t.
        micropolar = {"vorticityMethod": 1, "vorticity": transfer, "viscosityOmega": VISCOSITY_OMEGA,
                      "inertiaInverse": inertia_inverse}
        scene["Materials"][0].update(micropolar)
    scene_path = os.path.join(work, "scene.json")
    with open(scene_path, "w") as f:
        json.dump(scene, f, indent=1)
    env = splishsplash.preload_env()
    env["OMP_NUM_THREADS"] = str(threads)
    args = [sys.executable, os.path.abspath(__file__), "--child", scene_path, work, str(fps), str(1.0 / inertia_inverse),
            json.dumps(spec["gravity"]), str(spec["particle_radius"]), str(transfer), str(VISCOSITY_OMEGA)]
    proc = subprocess.run(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    with open(os.path.join(work, "log.txt"), "w") as f:
        f.write(proc.stdout)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-4000:])
        raise SystemExit("SPlisHSPlasH exited with status %d" % proc.returncode)
    for line in proc.stdout.splitlines():
        if line.startswith("HYSPH_PEER"):
            print(line)


def read_ply(path):
    with open(path, "rb") as f:
        names, n = [], 0
        while True:
            line = f.readline().decode().strip()
            if line.startswith("element vertex"):
                n = int(line.split()[2])
            elif line.startswith("property float"):
                names.append(line.split()[2])
            elif line == "end_header":
                break
        data = np.frombuffer(f.read(4 * n * len(names)), dtype="<f4").reshape(n, len(names))
    return {k: data[:, c].astype(np.float64) for c, k in enumerate(names)}


def frames(sim_dir, out_path):
    """hysph's frames: energies from frames.csv, enstrophy by this module's measure."""
    with open(os.path.join(sim_dir, "frames.csv")) as f:
        energy_rows = list(csv.DictReader(f))
    resolved = glob.glob(os.path.join(os.path.dirname(sim_dir), "scene.resolved.toml")) + glob.glob(
        os.path.join(sim_dir, "*.toml")
    )
    r = None
    for path in resolved:
        with open(path) as f:
            for line in f:
                if line.strip().startswith("particle_radius"):
                    r = float(line.split("=")[1].split("#")[0])
                    break
        if r:
            break
    if r is None:
        raise SystemExit("no particle_radius in the resolved scene next to " + sim_dir)
    rows = []
    for e in energy_rows:
        p = read_ply(os.path.join(sim_dir, "frame_%04d.ply" % int(e["frame"])))
        x = np.stack([p["x"], p["y"], p["z"]], 1)
        v = np.stack([p["vx"], p["vy"], p["vz"]], 1)
        m = np.full(len(x), 1000.0 * (2 * r) ** 3)
        rows.append([float(e["time"]), float(e["kinetic_energy"]), float(e["rotational_energy"]),
                     float(e["potential_energy"]), float(e["total_energy"]), float(m.sum()),
                     enstrophy(x, v, p["density"], m, r)])
    with open(out_path, "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(COLUMNS)
        out.writerows(rows)


def main():
    a = sys.argv[1:]
    if len(a) == 9 and a[0] == "--child":
        run_child(a[1], a[2], os.path.join(a[2], "samples.csv"), float(a[3]), float(a[4]), json.loads(a[5]),
                  float(a[6]), float(a[7]), float(a[8]))
        return
    if len(a) >= 3 and a[0] == "run":
        opts = {"--end": 1.5, "--fps": 20.0, "--transfer": 0.5, "--threads": 2}
        rest = a[3:]
        for k, val in zip(rest[::2], rest[1::2]):
            if k not in opts:
                raise SystemExit(__doc__)
            opts[k] = type(opts[k])(val)
        run(a[1], a[2], opts["--end"], opts["--fps"], opts["--transfer"], opts["--threads"])
        return
    if len(a) == 3 and a[0] == "frames":
        frames(a[1], a[2])
        return
    raise SystemExit(__doc__)


if __name__ == "__main__":
    main()
