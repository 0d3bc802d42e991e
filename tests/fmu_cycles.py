"""Instantiate/step/free an FMU many times in one FMPy process (run by tests/test_c_host.py
as its own process, so that a crash at exit counts too).

    python tests/fmu_cycles.py X.fmu CYCLES [NAME=VALUE ...]

Every tenth cycle sets the refused parameter values given on the command line; the others
use the defaults. Prints one JSON line: cycles, refused (how many initialisations logged an
error), ok (how many stepped to the end), rss_kb at cycle 100 and at the end.
"""

from __future__ import annotations

import json
import sys

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

STEPS, H = 10, 0.01
#: The route of a driver FMU (its String parameter ``route``): a straight 100 m at 10 m/s.
ROUTE = "s,x,y,heading,curvature,speed,accel\n0,0,0,0,0,10,0\n100,100,0,0,0,10,0\n"


def rss_kb() -> int:
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))


def main() -> None:
    path, cycles = sys.argv[1], int(sys.argv[2])
    bad = {k: float(v) for k, v in (a.split("=") for a in sys.argv[3:])}
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    route = [v.valueReference for v in md.modelVariables
             if v.name == "route" and v.type == "String"]
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output"]
    errors: list[str] = []

    def logger(env, name, status, category, message):  # noqa: ARG001 - FMI signature
        if status >= 3:
            errors.append(message.decode())

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    unzip = extract(path)
    refused = ok = 0
    rss_100 = 0
    for i in range(cycles):
        # FMPy's freeInstance also unloads the library, so each cycle loads it again.
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="cycle")
        # Debug logging off, as a batch host would: the errors must reach the logger anyway.
        fmu.instantiate(loggingOn=False, callbacks=callbacks)
        if route:
            fmu.setString(route, [ROUTE])
        if bad and i % 10 == 9:
            fmu.setReal([vr[k] for k in bad], list(bad.values()))
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        logged = len(errors)
        fmu.exitInitializationMode()
        refused += len(errors) > logged
        t, completed = 0.0, True
        for _ in range(STEPS):
            try:
                fmu.doStep(t, H)
            except FMICallException:  # fmi2Discard after a refused initialisation
                completed = False
                break
            t += H
        ok += completed
        fmu.getReal(outputs)
        fmu.terminate()
        fmu.freeInstance()
        if i == 99:
            rss_100 = rss_kb()
    print(json.dumps({"cycles": cycles, "refused": refused, "ok": ok,
                      "rss_kb_100": rss_100, "rss_kb_end": rss_kb()}))


if __name__ == "__main__":
    main()
