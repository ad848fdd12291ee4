"""The Windows FMU binary, run where it will run (run by .ci/run): the FMI 2.0 FMU packed for
linux64 and win64, then the project's own small host (host/fmi2_host.c) built twice from one
source, natively and with mingw-w64, steps the lane change in each binary, the Windows one
under Wine. The two runs' articulation angles agree within 1e-9 rad (the last bits of the two
builds may differ), and the Linux run matches `roadtrain simulate` as the
other hosts do (lane_change.py).

Usage: python wine_check.py ROADTRAIN_BINARY OUT_DIR
"""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np

from lane_change import STEP, finish, read_csv, reference, repo_text, sci

roadtrain, out = sys.argv[1], os.path.abspath(sys.argv[2])
os.makedirs(out, exist_ok=True)
here = os.path.dirname(os.path.abspath(__file__))
failures, report = [], []

fmu = os.path.join(out, "ems-linux64-win64.fmu")
packed = subprocess.run([roadtrain, "fmu", "--fmi", "2", "--platform", "linux64,win64",
                         "--out", fmu], capture_output=True, text=True)
if packed.returncode != 0:
    sys.exit(f"roadtrain fmu --platform linux64,win64 failed: {packed.stderr}")
unzipped = os.path.join(out, "ems")
with zipfile.ZipFile(fmu) as z:
    z.extractall(unzipped)
    names = z.namelist()
for want in ("binaries/linux64/roadtrain.so", "binaries/win64/roadtrain.dll"):
    if want not in names:
        failures.append(f"the FMU has no {want}")
root = ET.parse(os.path.join(unzipped, "modelDescription.xml")).getroot()
vr = {v.get("name"): v.get("valueReference") for v in root.iter("ScalarVariable")}
args = [root.get("guid"), vr["initial_speed_m_s"], vr["steer_rad"], vr["phi1_rad"],
        vr["phi2_rad"]]

source = os.path.join(here, "host", "fmi2_host.c")
native, windows = os.path.join(out, "fmi2_host"), os.path.join(out, "fmi2_host.exe")
subprocess.run(["gcc", "-O2", "-Wall", "-Werror", "-o", native, source, "-ldl", "-lm"],
               check=True)
subprocess.run(["x86_64-w64-mingw32-gcc", "-O2", "-Wall", "-Werror", "-static", "-o", windows,
                source], check=True)
# Wine 8 lacks bcryptprimitives.dll (Windows 10 has it; Rust's standard library imports it):
# a stand-in beside the host, which the loader finds first (host/bcryptprimitives.c).
wine_version = subprocess.run(["wine", "--version"], capture_output=True, text=True).stdout
if wine_version.startswith("wine-8"):
    subprocess.run(["x86_64-w64-mingw32-gcc", "-O2", "-Wall", "-Werror", "-shared", "-o",
                    os.path.join(out, "bcryptprimitives.dll"),
                    os.path.join(here, "host", "bcryptprimitives.c"), "-ladvapi32"], check=True)
    report.append(f"{wine_version.strip()}: bcryptprimitives.dll stood in for by "
                  "host/bcryptprimitives.c")

resources = os.path.join(unzipped, "resources")
linux_csv = os.path.join(out, "linux.csv")
subprocess.run([native, os.path.join(unzipped, "binaries/linux64/roadtrain.so"),
                f"file://{resources}", *args, linux_csv], check=True)


def wine_path(p):
    """`p` as Wine's Windows programs see it (drive Z: is the Unix root)."""
    return "Z:" + p.replace("/", "\\")


env = dict(os.environ, WINEDEBUG="-all", WINEPREFIX=os.path.join(out, "wineprefix"),
           WINEDLLOVERRIDES="mscoree,mshtml=")
windows_csv = os.path.join(out, "windows.csv")
ran = subprocess.run(["wine", windows, wine_path(os.path.join(unzipped, "binaries/win64/roadtrain.dll")),
                      "file:///" + wine_path(resources).replace("\\", "/"), *args,
                      wine_path(windows_csv)], env=env, capture_output=True, text=True,
                     timeout=600)
if ran.returncode != 0:
    sys.exit(f"the Windows host under Wine failed ({ran.returncode}): {ran.stderr[-2000:]}")


linux, win = read_csv(linux_csv), read_csv(windows_csv)
if len(linux["t_s"]) != 1000 or len(win["t_s"]) != 1000:
    failures.append(f"{len(linux['t_s'])} Linux and {len(win['t_s'])} Windows steps, not 1000")
else:
    largest = max(float(np.max(np.abs(win[k] - linux[k]))) for k in ("phi1_rad", "phi2_rad"))
    report.append(f"win64 under Wine against linux64, 1000 steps of {STEP} s: articulation "
                  f"angles within {largest:.3e} rad (tolerance 1e-9)")
    if not largest <= 1e-9:
        failures.append(f"the Windows binary differs from the Linux one by {largest} rad")
    said = repo_text("docs/cosimulation.md")
    if f"within {sci(largest)} rad of the Linux binary" not in said and largest > 0:
        failures.append(f"docs/cosimulation.md must say the win64 binary runs within "
                        f"{sci(largest)} rad of the Linux binary")
    if largest == 0 and "bit-identical to the Linux binary" not in said:
        failures.append("docs/cosimulation.md must say the win64 binary is bit-identical to "
                        "the Linux binary")
    # The Linux run against `simulate`, as for the other hosts (angles only: this host
    # records no positions).
    ref = reference(roadtrain, out)
    for k in ("phi1_rad", "phi2_rad"):
        err = float(np.max(np.abs(linux[k] - np.interp(linux["t_s"], ref["t_s"], ref[k]))))
        report.append(f"the project's host, linux64: {k} largest difference from simulate "
                      f"{err:.3e} (tolerance 1e-06)")
        if not err < 1e-6:
            failures.append(f"the project's host: {k} differs from simulate by {err}")

finish(report, failures, "Windows FMU checks passed")
