"""The run's progress line (tqdm): what a log file and a terminal show."""

import io

from cutting.progress import Progress


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_plain_lines_off_a_terminal_hold_time_rate_and_eta():
    buf = io.StringIO()
    bar = Progress(1e-4, label="baseline sph", stream=buf, log_every=0.0)
    bar.update(2.5e-5, 250, "max_speed 12.5")
    bar.update(5e-5, 500, "max_speed 13")
    lines = buf.getvalue().splitlines()
    assert len(lines) == 2 and "\r" not in buf.getvalue()
    last = lines[-1]
    assert last.startswith("baseline sph") and "50.0%" in last
    assert "t=5e-05/0.0001 s" in last          # simulated time / end
    assert "500 steps" in last and "steps/s" in last
    assert "ETA " in last and "ETA ?" not in last and "max_speed 13" in last
    bar.close("complete")
    final = buf.getvalue().splitlines()[-1]
    assert "500 steps" in final and final.endswith("complete")


def test_plain_lines_are_periodic():
    buf = io.StringIO()
    bar = Progress(1.0, stream=buf, log_every=3600.0)
    for k in range(100):
        bar.update(k / 100, k)
    assert buf.getvalue() == ""  # nothing before log_every has passed
    bar.close("stopped")
    assert buf.getvalue().count("\n") == 1 and "stopped" in buf.getvalue()


def test_terminal_redraws_in_place_and_close_ends_the_line():
    buf = _Tty()
    bar = Progress(1e-4, label="run", stream=buf)
    bar.update(5e-5, 10)
    bar.close("complete")
    out = buf.getvalue()
    assert out.startswith("\r") and out.endswith("\n") and out.count("\n") == 1
    assert "complete" in out.splitlines()[-1].split("\r")[-1]
    assert "t=5e-05/0.0001 s" in out and "ETA" in out


def test_disabled_writes_nothing():
    buf = _Tty()
    bar = Progress(1.0, stream=buf, enabled=False)
    bar.update(0.5, 5)
    bar.close("complete")
    assert buf.getvalue() == ""


def test_a_last_step_past_the_end_shows_100_percent_and_no_warning(recwarn):
    buf = io.StringIO()
    bar = Progress(1e-4, stream=buf, log_every=0.0)
    bar.update(1.0001e-4, 10)
    bar.close("complete")
    assert "100.0%" in buf.getvalue() and "-00:00" not in buf.getvalue()
    assert not [w for w in recwarn if "clamping" in str(w.message)]
