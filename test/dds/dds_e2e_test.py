"""End-to-end DDS tests: the SITL image with its bridge (build/bin/omnindt --realtime) and
companion programs as separate processes (ndt_monitor, dds_peer). Run by ctest inside
test/support/dds_netns.sh (own network namespace); each test uses its own domain id.

Most tests stop ndt_mission and publish its topics from the image's shell (`uorb publish`) to control what
is sent; ReferenceMissionOverDds and CompanionCommandStartsAMeasurementCycle fly the real
ndt_mission on the mock-up wall (about 100 s and 65 s of real time).
"""
import csv
import os
import re
import shutil
import signal
import subprocess
import time
import unittest

OMNINDT = os.environ.get("OMNINDT_BIN", "../../build/bin/omnindt")
MONITOR = os.environ.get("NDT_MONITOR", "../../build/bin/ndt_monitor")
PEER = os.environ.get("DDS_PEER", "../../build/bin/dds_peer")
ULOG = os.environ.get("OMNINDT_ULOG_BIN", "../../build/bin/omnindt-ulog")
UPLOAD = os.environ.get("DDS_PLAN_UPLOAD", "../../build/bin/dds_plan_upload")
ECHO = os.environ.get("DDS_ECHO", "../../build/bin/dds_echo")
ROMFS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "ROMFS")
WORK = os.environ.get("E2E_WORKDIR", "/tmp/omnindt_dds_e2e")


def workdir(name):
    d = os.path.join(WORK, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def image(wd, domain, script, ns=None):
    """Starts the image in real time; the bridge restarted on `domain` (and namespace) first."""
    start = f"dds_bridge stop; dds_bridge start -d {domain}" + (f" -n {ns}" if ns else "")
    with open(os.path.join(wd, "image.log"), "w") as log:
        return subprocess.Popen([OMNINDT, "--realtime", "-d", os.path.join(wd, "img"), "-c", f"{start}; {script}"],
                                stdout=log, stderr=subprocess.STDOUT, text=True)


def finish(proc, timeout=120):
    proc.wait(timeout=timeout)
    return proc.returncode


def read(path):
    with open(path) as f:
        return f.read()


def run(args, timeout=120):
    return subprocess.run(args, capture_output=True, text=True, timeout=timeout)


def summary(text, vehicle, topic):
    m = re.search(rf"summary \[{re.escape(vehicle)}\] {topic}: (\d+) samples, ([0-9.]+) Hz", text)
    return (int(m.group(1)), float(m.group(2))) if m else (0, 0.0)


def ulog_rows(wd, topic):
    logs = [os.path.join(dp, f) for dp, _, fs in os.walk(os.path.join(wd, "img", "log")) for f in fs if f.endswith(".ulg")]
    assert len(logs) == 1, logs
    r = run([ULOG, "csv", logs[0], topic])
    if r.returncode != 0:
        return []
    return list(csv.DictReader(r.stdout.splitlines()))


def rate_from_log(rows):
    t = [int(r["timestamp"]) for r in rows]
    return (len(t) - 1) * 1e6 / (t[-1] - t[0]) if len(t) > 1 else 0.0


def bridge_in(text, topic):
    m = re.search(rf"rt/\S*fmu/in/{topic}\s+\S+\s+accepted\s+(\d+)\s+rejected\s+(\d+)", text)
    return (int(m.group(1)), int(m.group(2))) if m else (None, None)


def readline(proc, timeout):
    """A line of the process's stdout, or '' after `timeout` seconds."""
    import select
    ready, _, _ = select.select([proc.stdout], [], [], timeout)
    return proc.stdout.readline() if ready else ""


def perf(text, item):
    m = re.search(rf"{item}: interval: (\d+) events, ([0-9.]+)us avg, ([0-9.]+)us min, ([0-9.]+)us max, ([0-9.]+)us rms", text)
    return {"n": int(m.group(1)), "avg": float(m.group(2)), "max": float(m.group(4)), "rms": float(m.group(5))} if m else None


class E2E(unittest.TestCase):
    maxDiff = None

    def test_StatusRatesMeasurementsAndTrigger(self):
        wd = workdir("status")
        img = image(wd, 121, "ndt_mission stop; sleep 2; "
                    "uorb publish ndt_mission_status phase=4 point_id=3 cycle=1 active=true -n 40 -r 10; "
                    "uorb publish thickness_measurement point_id=1 cycle=1 thickness_mean=5.01 sample_count=40; "
                    "uorb publish thickness_measurement point_id=2 cycle=1 thickness_mean=5.02 sample_count=41; "
                    "uorb publish thickness_measurement point_id=3 cycle=1 status=1 reason=5 thickness_mean=nan; "
                    "sleep 0.1; uorb publish ndt_mission_status phase=0 point_id=3 -n 20 -r 10; sleep 1; dds_bridge status")
        mon = run([MONITOR, "--domain", "121", "--duration", "9", "--csv", os.path.join(wd, "mon.csv"),
                   "--trigger", "start:4@1"], timeout=60)
        self.assertEqual(finish(img), 0, read(os.path.join(wd, "image.log")))
        out = mon.stdout
        print(out)
        self.assertEqual(mon.returncode, 0, mon.stderr)
        # Against what the vehicle published (its flight log): ndt_mission_status (60 samples at
        # the shell's 10 Hz, the topic's limit, never faster) arrives complete and at the source's rate;
        # vehicle_status (the commander's 10 Hz) at the source's rate.
        logged = ulog_rows(wd, "ndt_mission_status")
        src = rate_from_log(logged)
        n, hz = summary(out, "vehicle", "ndt_mission_status")
        self.assertGreaterEqual(len(logged), 55)
        # Keep-last-1 (a state topic: the latest is what matters): when the machine starves the
        # bridge's thread, a sample superseded before it was sent is replaced, not queued
        # (lib/dds/README.md). One such loss in the run is allowed, never an extra sample.
        self.assertLessEqual(n, len(logged), out)
        self.assertGreaterEqual(n, len(logged) - 1, out)
        self.assertAlmostEqual(hz, src, delta=0.03 * src)
        n, hz = summary(out, "vehicle", "vehicle_status")
        src = rate_from_log(ulog_rows(wd, "vehicle_status"))
        self.assertGreaterEqual(n, 60, out)
        self.assertAlmostEqual(src, 10.0, delta=1.0)
        self.assertAlmostEqual(hz, src, delta=0.05 * src)
        self.assertIn("mission APPROACH, point 3 cycle 1", out)
        self.assertIn("measurement point 1 cycle 1: 5.010 mm", out)
        self.assertIn("measurement point 3 cycle 1: FAILED (reason 5)", out)
        with open(os.path.join(wd, "mon.csv")) as f:
            rows = list(csv.DictReader(f))
        measured = [r for r in rows if r["topic"] == "thickness_measurement"]
        self.assertEqual([r["point_id"] for r in measured], ["1", "2", "3"], "every measurement, in order")
        self.assertEqual(measured[2]["status"], "FAILED")
        self.assertIn("sent NDT start (point 4)", out)
        # The trigger reached the bus, from outside, stamped (time sync converged first).
        cmds = [r for r in ulog_rows(wd, "vehicle_command") if r["command"] == "31010"]
        self.assertEqual(len(cmds), 1, cmds)
        self.assertEqual(float(cmds[0]["param1"]), 1.0)
        self.assertEqual(float(cmds[0]["param2"]), 4.0)
        self.assertEqual(cmds[0]["from_external"], "1")
        self.assertEqual(bridge_in(read(os.path.join(wd, "image.log")), "vehicle_command"), (1, 0))

    def test_LateJoiningMonitorGetsTheLastMeasurements(self):
        wd = workdir("latejoin")
        script = "ndt_mission stop; sleep 1; " + "; ".join(
            f"uorb publish thickness_measurement point_id={i} cycle=1 thickness_mean=5.{i}; sleep 0.05" for i in range(1, 6))
        img = image(wd, 122, script + "; sleep 9")
        time.sleep(6)  # the measurements are long sent when the monitor starts
        mon = run([MONITOR, "--domain", "122", "--duration", "3", "--csv", os.path.join(wd, "mon.csv")], timeout=30)
        self.assertEqual(finish(img), 0)
        print(mon.stdout)
        n, _ = summary(mon.stdout, "vehicle", "thickness_measurement")
        self.assertEqual(n, 5, "transient local, depth 16: every measurement sent before it joined")
        self.assertIn("measurement point 5 cycle 1: 5.500 mm", mon.stdout)
        n, _ = summary(mon.stdout, "vehicle", "vehicle_status")
        self.assertGreater(n, 0)

    def test_OffboardTrajectoryMovesTheVehicle(self):
        wd = workdir("offboard")
        img = image(wd, 123, "sleep 22; listener vehicle_local_position; commander status")
        peer = run([PEER, "offboard", "--domain", "123", "--to", "1.0,0.5,-1.5", "--duration", "18"], timeout=60)
        self.assertEqual(finish(img), 0)
        log = read(os.path.join(wd, "image.log"))
        print(peer.stdout)
        self.assertEqual(peer.returncode, 0, peer.stdout + log)
        x = float(re.search(r"\n\s+x: (\S+)", log).group(1))
        y = float(re.search(r"\n\s+y: (\S+)", log).group(1))
        z = float(re.search(r"\n\s+z: (\S+)", log).group(1))
        self.assertAlmostEqual(x, 1.0, delta=0.5, msg=log)
        self.assertAlmostEqual(y, 0.5, delta=0.5)
        self.assertAlmostEqual(z, -1.5, delta=0.5)
        self.assertIn("commander: mode offboard (command)", log)
        self.assertIn("commander: armed (command)", log)
        # The companion stopped streaming at 18 s: the vehicle holds where it was.
        self.assertIn("failsafe: hold", log)
        self.assertIn("nav hold (pilot: offboard) FAILSAFE", log)
        self.assertTrue(ulog_rows(wd, "offboard_trajectory_setpoint"), "setpoints reached the bus")

    def test_InvalidInboundSamplesAreRefusedAndCounted(self):
        wd = workdir("invalid")
        img = image(wd, 124, "sleep 14; dds_bridge status")
        peer = run([PEER, "invalid", "--domain", "124"], timeout=60)
        self.assertEqual(finish(img), 0)
        log = read(os.path.join(wd, "image.log"))
        print(peer.stdout)
        self.assertEqual(peer.returncode, 0, peer.stdout + log)
        # Nothing refused reached the bus: only the 4 land commands the rate limit let through.
        cmds = ulog_rows(wd, "vehicle_command")
        self.assertEqual(len(cmds), 4, cmds)
        self.assertTrue(all(r["command"] == "21" for r in cmds))
        self.assertEqual(ulog_rows(wd, "offboard_trajectory_setpoint"), [])
        self.assertIn("wrong_target", log)

    def test_StalledReaderDoesNotChangeControlTiming(self):
        # The same companion subscribed to every topic, once alive and once frozen (SIGSTOP): the
        # control loops' intervals must not tell the two apart. (With no companion at all nothing
        # is sent, which is cheaper: printed for reference.)
        figures = {}
        for case in ("no_reader", "live_reader", "frozen_reader"):
            wd = workdir(f"stall_{case}")
            img = image(wd, 125, "sleep 4; perf; sleep 10; perf; dds_bridge status")
            peer = None
            if case != "no_reader":
                peer = subprocess.Popen([PEER, "stall", "--domain", "125"], stdout=subprocess.PIPE, text=True)
                line = readline(peer, 40).strip()
                m = re.fullmatch(r"ready (\d+) of (\d+)", line)
                if not m or m.group(1) != m.group(2):
                    peer.kill()
                    img.kill()
                self.assertTrue(m and m.group(1) == m.group(2), line)
                topics = int(m.group(2))
                peer.stdout.close()
                if case == "frozen_reader":
                    os.kill(peer.pid, signal.SIGSTOP)  # frozen with every writer matched
            self.assertEqual(finish(img), 0)
            if peer is not None:
                os.kill(peer.pid, signal.SIGKILL)
                peer.wait()
            log = read(os.path.join(wd, "image.log"))
            after = log[log.rindex("simulator: cycle"):]  # the second perf, 14 s from boot
            figures[case] = {item: perf(after, item) for item in ("simulator", "omni_control", "estimator")}
            figures[case]["write_max_us"] = max(int(w) for w in re.findall(r"write max (\d+) us", log))
            figures[case]["readers"] = sum(int(r) for r in re.findall(r"readers (\d+)", log))
        for case, f in figures.items():
            print(case, f)
        self.assertEqual(figures["frozen_reader"]["readers"], topics, "the frozen companion still matches every writer")
        for item in ("simulator", "omni_control", "estimator"):
            a, b = figures["live_reader"][item], figures["frozen_reader"][item]
            self.assertIsNotNone(a, item)
            self.assertIsNotNone(b, item)
            self.assertAlmostEqual(b["avg"], a["avg"], delta=0.05 * a["avg"], msg=item)
            self.assertLess(b["rms"], 2.0 * a["rms"] + 300.0, f"{item}: jitter with a frozen reader")
        self.assertLess(figures["frozen_reader"]["write_max_us"], 20000, "no write() waited for the frozen reader")

    def test_ReferenceMissionOverDds(self):
        # The reference experiment (make sitl's job, in real time): every measurement the vehicle
        # records reaches the monitor, the mission status at its rate.
        wd = workdir("reference")
        img = image(wd, 127, "source sitl/mockup_wall; rc_sim play ndt_reference.scenario; sleep 97; ndt_mission status")
        mon = run([MONITOR, "--domain", "127", "--duration", "99", "--csv", os.path.join(wd, "mon.csv")], timeout=150)
        self.assertEqual(finish(img, 150), 0)
        print(mon.stdout)
        logged = ulog_rows(wd, "thickness_measurement")
        self.assertEqual(len(logged), 2, "the reference experiment records two cycles")
        with open(os.path.join(wd, "mon.csv")) as f:
            rows = list(csv.DictReader(f))
        got = [r for r in rows if r["topic"] == "thickness_measurement"]
        self.assertEqual([r["cycle"] for r in got], [r["cycle"] for r in logged])
        for mine, theirs in zip(got, logged):
            self.assertEqual(mine["status"], "OK")
            self.assertAlmostEqual(float(mine["thickness_mean_mm"]), float(theirs["thickness_mean"]), places=3)
            self.assertAlmostEqual(float(mine["thickness_mean_mm"]), 19.0, delta=0.1)
        status = ulog_rows(wd, "ndt_mission_status")
        n, hz = summary(mon.stdout, "vehicle", "ndt_mission_status")
        src = rate_from_log(status)
        self.assertAlmostEqual(hz, min(src, 10.0), delta=0.1 * min(src, 10.0))
        phases = [r["phase"] for r in rows if r["topic"] == "ndt_mission_status"]
        for p in ("APPROACH", "CONTACT", "MEASURE", "RETRACT"):
            self.assertIn(p, phases)

    def test_CompanionCommandStartsAMeasurementCycle(self):
        # No NDT switch: the companion's DO_NDT start (time-synced, over DDS) runs the cycle.
        wd = workdir("companion_trigger")
        scenario = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ndt_companion.scenario")
        img = image(wd, 128, f"source sitl/mockup_wall; rc_sim play {scenario}; sleep 64; ndt_mission status")
        mon = run([MONITOR, "--domain", "128", "--duration", "62", "--csv", os.path.join(wd, "mon.csv"),
                   "--trigger", "start@13"], timeout=120)
        self.assertEqual(finish(img, 120), 0)
        print(mon.stdout)
        self.assertIn("[vehicle] sent NDT start", mon.stdout)
        self.assertIn("[vehicle] NDT command accepted", mon.stdout)
        with open(os.path.join(wd, "mon.csv")) as f:
            rows = list(csv.DictReader(f))
        measured = [r for r in rows if r["topic"] == "thickness_measurement"]
        self.assertEqual(len(measured), 1, measured)
        self.assertEqual(measured[0]["status"], "OK")
        self.assertAlmostEqual(float(measured[0]["thickness_mean_mm"]), 19.0, delta=0.1)
        started = [r for r in rows if r["topic"] == "ndt_mission_status" and r["active"] == "1"]
        self.assertTrue(started)
        self.assertEqual({r["source"] for r in started}, {"2"}, "SOURCE_COMMAND: started by the companion")

    def test_PlanUploadStartAndRefusalsOverDds(self):
        # A companion uploads a malformed plan (refused, naming its line), then the bundled example
        # (one piece left out of the first pass: sent again when the vehicle reports it missing)
        # and flies it (accepted, started by DO_NDT SORTIE_START; progress on ndt_mission_status
        # over DDS), then another plan while the sortie flies (refused: busy). The image aborts the
        # sortie itself at the end. Nothing here depends on the control loop's timing.
        wd = workdir("plan_upload")
        example = os.path.join(ROMFS, "sortie", "two_walls.plan.yaml")
        bad = os.path.join(wd, "bad.plan.yaml")
        with open(example) as f:
            lines = f.read().splitlines(keepends=True)
        lines.insert(5, "colour: blue\n")  # line 6: not a plan key
        with open(bad, "w") as f:
            f.write("".join(lines))
        img = image(wd, 129, "sleep 30; ndt_mission sortie abort; sleep 1; ndt_mission status; dds_bridge status")
        up = [UPLOAD, "--domain", "129", "--timeout", "20"]
        refused = run(up + ["--id", "1001", bad], timeout=60)
        started = run(up + ["--id", "1002", "--skip", "3", "--start", example], timeout=60)  # piece 3 lost once
        echo = run([ECHO, "--domain", "129", "--timeout", "5", "ndt_mission_status"], timeout=30)
        busy = run(up + ["--id", "1003", example], timeout=60)
        self.assertEqual(finish(img), 0, read(os.path.join(wd, "image.log")))
        log = read(os.path.join(wd, "image.log"))
        for r in (refused, started, echo, busy):
            print(r.stdout, r.stderr)
        self.assertEqual(refused.returncode, 1, refused.stderr)
        self.assertIn(f"refused (invalid plan): {bad}:6:1: unknown key 'colour'", refused.stderr)
        self.assertEqual(started.returncode, 0, started.stderr + log)
        self.assertIn("vehicle has 15 of 16 chunks: sending again from 3", started.stdout)
        self.assertIn("accepted: 'mock-up corner, two walls', 10 points (upload 1002)", started.stdout)
        self.assertIn("sortie started", started.stdout)
        self.assertEqual(echo.returncode, 0, echo.stderr)
        self.assertIn("point_count: 10", echo.stdout)
        self.assertEqual(busy.returncode, 1, busy.stderr)
        self.assertIn("refused (busy): a sortie is flying", busy.stderr)
        # The vehicle's side, from its flight log: the statuses of each upload, the start command
        # from outside, every piece through the bridge's check.
        statuses = ulog_rows(wd, "sortie_plan_status")
        final = {}
        for r in statuses:
            if r["state"] != "1":
                final.setdefault(r["upload_id"], []).append((r["state"], r["refusal"]))
        self.assertEqual(final["1001"][0], ("3", "6"), "refused: invalid")
        self.assertEqual([s for s, _ in final["1002"]][:2], ["2", "4"], "accepted, then started")
        self.assertEqual(final["1003"][0], ("3", "7"), "refused: busy")
        starts = [r for r in ulog_rows(wd, "vehicle_command") if r["command"] == "31010" and float(r["param1"]) == 4.0]
        self.assertEqual(len(starts), 1, starts)
        self.assertEqual(float(starts[0]["param2"]), 1002.0)
        self.assertEqual(starts[0]["from_external"], "1")
        sortie = [r for r in ulog_rows(wd, "ndt_mission_status") if r["point_count"] == "10"]
        self.assertTrue(sortie, "the sortie's progress")
        accepted, rejected = bridge_in(log, "sortie_plan_chunk")
        self.assertEqual(rejected, 0, log)
        self.assertGreaterEqual(accepted, 48, "three uploads of 16 pieces (and the resent ones)")
        self.assertIn("sortie_plan_status", log)

    def test_ThreeVehiclesOneDomainOneMonitor(self):
        wds, imgs = [], []
        for k in (1, 2, 3):
            wd = workdir(f"fleet_{k}")
            wds.append(wd)
            imgs.append(image(wd, 126, f"ndt_mission stop; param set DDS_SYS_ID {k}; sleep 2; "
                              f"uorb publish ndt_mission_status phase={k + 3} point_id={10 * k} active=true -n 60 -r 10; "
                              f"dds_bridge status", ns=f"uav_{k}"))
        mon = run([MONITOR, "--domain", "126", "--vehicle", "uav_1", "--vehicle", "uav_2", "--vehicle", "uav_3",
                   # 12 s for a 6 s burst that starts 2 s after each image's boot: a slow boot (a
                   # sanitizer build, a loaded machine) shifts it, and 8 s cut its end off (40 of 60).
                   "--duration", "12", "--csv", os.path.join(wds[0], "mon.csv"), "--trigger", "start:7@1"], timeout=60)
        for img in imgs:
            self.assertEqual(finish(img), 0)
        print(mon.stdout)
        with open(os.path.join(wds[0], "mon.csv")) as f:
            rows = list(csv.DictReader(f))
        for k in (1, 2, 3):
            # (active: the shell's samples; the first may be the stopped mission's idle state)
            mine = [r for r in rows if r["vehicle"] == f"uav_{k}" and r["topic"] == "ndt_mission_status" and r["active"] == "1"]
            self.assertGreater(len(mine), 40, f"uav_{k}")
            self.assertEqual({r["point_id"] for r in mine}, {str(10 * k)}, f"uav_{k}'s status only")
            n, hz = summary(mon.stdout, f"uav_{k}", "vehicle_status")
            self.assertGreater(n, 30)
            self.assertIn(f"[uav_{k}] sent NDT start (point 7)", mon.stdout)
            # Each vehicle took exactly one trigger: its own.
            self.assertEqual(bridge_in(read(os.path.join(wds[k - 1], "image.log")), "vehicle_command"), (1, 0))


if __name__ == "__main__":
    unittest.main()
