"""The lossy proxy's impairments without sockets (``gcs.netem.Impairer``): each happens at its
configured rate for a seed, the same seed gives the same fates, loss 0 forwards everything in
order; bad values are refused; ``gcs proxy`` maps its flags and refuses bad ones in one line."""

import math
from types import SimpleNamespace

import pytest

from gcs.cli.proxy import impairments
from gcs.netem import Impairer, Impairment
from tests.unit.gcs.test_cli import one_line_error, run_main

N = 8000


def datagrams(n: int = N) -> list[bytes]:
    return [i.to_bytes(4, "big") + bytes(range(20)) for i in range(n)]


def run(imp: Impairment, seed: int = 1, n: int = N, step_s: float = 0.001) -> tuple:
    """Push n datagrams 1 ms apart, then drain: (what came out, the counts)."""
    im = Impairer(imp, seed)
    out = []
    t = 0.0
    for d in datagrams(n):
        im.push(d, t)
        out += im.pop_due(t)
        t += step_s
    out += im.pop_due(t + 1e6)
    return out, im.stats()


def test_no_impairment_forwards_everything_in_order():
    out, st = run(Impairment())
    assert out == datagrams()
    assert (st.received, st.forwarded, st.dropped) == (N, N, 0)
    assert st.duplicated == st.reordered == st.truncated == st.corrupted == 0


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_loss_duplicates_and_reordering_happen_at_their_rates(seed):
    out, st = run(Impairment(loss=0.3, duplicate=0.05, reorder=0.05), seed)
    assert st.received == N
    assert st.dropped / N == pytest.approx(0.3, abs=0.02)
    kept = N - st.dropped
    assert st.duplicated / kept == pytest.approx(0.05, abs=0.01)
    assert st.reordered / kept == pytest.approx(0.05, abs=0.012)
    assert len(out) == kept + st.duplicated == st.forwarded
    ids = [int.from_bytes(d[:4], "big") for d in out]
    assert len(set(ids)) == kept
    assert len(ids) - len(set(ids)) == st.duplicated
    inversions = sum(1 for a, b in zip(ids, ids[1:], strict=False) if b < a)
    assert inversions == pytest.approx(st.reordered, rel=0.05)   # each held one goes late once
    assert all(d[4:] == bytes(range(20)) for d in out)


def test_truncation_and_corruption_at_their_rates():
    out, st = run(Impairment(truncate=0.1, corrupt=0.2), seed=4)
    assert st.truncated / N == pytest.approx(0.1, abs=0.012)
    assert st.corrupted / N == pytest.approx(0.2, abs=0.015)
    whole = datagrams()
    short = [d for d in out if len(d) < 24]
    assert len(short) == st.truncated
    flipped = [sum(a != b for a, b in zip(d, w, strict=True))
               for d, w in zip(out, whole, strict=True) if len(d) == 24 and d != w]
    # a corrupted datagram that was also cut short is counted among the short ones
    assert st.corrupted * 0.85 < len(flipped) <= st.corrupted and max(flipped) <= 3


def test_the_same_seed_gives_the_same_fates_and_another_seed_others():
    imp = Impairment(loss=0.3, duplicate=0.05, reorder=0.05, truncate=0.05, corrupt=0.05)
    assert run(imp, 7, n=3000) == run(imp, 7, n=3000)
    assert run(imp, 7, n=3000)[0] != run(imp, 8, n=3000)[0]


def test_loss_decisions_do_not_depend_on_the_other_impairments():
    lost = run(Impairment(loss=0.3), 5, n=3000)[1].dropped
    assert run(Impairment(loss=0.3, duplicate=0.5, corrupt=0.5), 5, n=3000)[1].dropped == lost


def test_delay_and_jitter_hold_datagrams_back():
    im = Impairer(Impairment(delay_s=0.1, jitter_s=0.02), 3)
    for i in range(100):
        im.push(bytes([i]), 0.0)
    assert im.pop_due(0.079) == []
    assert len(im.pop_due(0.121)) == 100
    assert im.next_due_s() is None


def test_a_held_datagram_is_released_after_the_hold_even_alone():
    im = Impairer(Impairment(reorder=1.0), 3, reorder_hold_s=0.05)
    im.push(b"a", 0.0)
    assert im.pop_due(0.01) == [] and im.next_due_s() == pytest.approx(0.05)
    assert im.pop_due(0.05) == [b"a"]


@pytest.mark.parametrize("kw", [{"loss": 1.5}, {"duplicate": -0.1}, {"corrupt": math.nan},
                                {"delay_s": -1.0}, {"jitter_s": math.inf}, {"loss": "0.3"}])
def test_bad_impairments_are_refused(kw):
    with pytest.raises(ValueError):
        Impairment(**kw)


def flags(**kw) -> SimpleNamespace:
    stems = ("loss", "duplicate", "reorder", "delay_ms", "jitter_ms", "truncate", "corrupt")
    base = {f"{w}{s}": None for s in stems for w in ("", "up_", "down_")}
    return SimpleNamespace(**{**base, **kw})


def test_plain_flags_set_both_ways_and_directed_ones_override():
    up, down = impairments(flags(loss="0.3", down_loss="0.1", up_delay_ms="20", duplicate="0.05"))
    assert up == Impairment(loss=0.3, delay_s=0.02, duplicate=0.05)
    assert down == Impairment(loss=0.1, duplicate=0.05)


@pytest.mark.parametrize("args, needle", [
    (["--loss", "1.5"], "--loss must be a probability"),
    (["--up-reorder", "x"], "--up-reorder: must be a number"),
    (["--down-delay-ms", "-5"], "--down-delay-ms must be >= 0"),
    (["--seed", "1.5"], "--seed must be a whole number"),
    (["--listen", "70000"], "--listen: port out of range"),
])
def test_gcs_proxy_refuses_bad_values_in_one_line(capsys, args, needle):
    base = {"--listen": "14560", "--to": "127.0.0.1:14550"}
    for k in args[::2]:
        base.pop(k, None)
    argv = ["proxy", *[x for kv in base.items() for x in kv], *args]
    one_line_error(run_main(capsys, *argv), 2, needle)


def test_gcs_proxy_refuses_a_bad_target(capsys):
    one_line_error(run_main(capsys, "proxy", "--listen", "14560", "--to", "14550"), 2,
                   "--to: expected HOST:PORT")
