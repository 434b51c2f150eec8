"""The reproduce service's core (reproduction/service.py) and the controller's inbox, no DDS."""

import math
from types import SimpleNamespace

import pytest

from graspil_ros.reproduction.messages import divergences_of, Inbox
from graspil_ros.reproduction.service import Reproducer, SimLink


def _params(tmp_path):
    return SimpleNamespace(model_directory=str(tmp_path), service_timeout=0.1,
                           object_friction=1.0, lift_height=0.02, hold_window=0.5,
                           steady_window=1.0, approach_time=0.5, hold_time=1.5, record=False,
                           bag_directory=str(tmp_path))


def _link(calls, prepare_error='', fresh=True):
    return SimLink(prepare=lambda r, m, mu, g: calls.append(('prepare', r, m, mu, g))
                   or prepare_error,
                   wait_fresh=lambda timeout: fresh, state=lambda: None,
                   stamp=lambda: None, divergences=lambda: (0, ''),
                   start=lambda s: calls.append(('start', s)),
                   finish=lambda: calls.append(('finish',)))


def _request(model='none', radius=0.04, mass=0.4):
    return SimpleNamespace(model=model, object_radius=radius, object_mass=mass,
                           force_control=True, smoothing=0.0)


def test_unknown_model_is_refused_before_the_simulator_is_touched(tmp_path):
    calls = []
    result = Reproducer(_params(tmp_path), lambda: None, None, _link(calls), '/hand_sim',
                        {})(_request('missing'))
    assert not result.success and 'unknown model' in result.message
    assert math.isnan(result.max_sigma) and calls == []


@pytest.mark.parametrize('radius', [0.0, -1.0, math.nan, math.inf])
def test_bad_request_is_refused_with_its_reason(tmp_path, radius):
    calls = []
    result = Reproducer(_params(tmp_path), lambda: None, None, _link(calls), '/hand_sim',
                        {})(_request(radius=radius))
    assert not result.success and 'object_radius' in result.message and calls == []


def test_simulator_errors_are_the_answer(tmp_path, monkeypatch):
    from graspil_ros.hand.layout import GRASPS
    import graspil_ros.reproduction.service as service
    monkeypatch.setattr(service, 'plan', lambda request, directory: (None, None, 'tension',
                                                                     GRASPS['tripod']))
    calls = []
    result = Reproducer(_params(tmp_path), lambda: None, None,
                        _link(calls, prepare_error='the simulator refused the object: x'),
                        '/hand_sim', {})(_request())
    assert result.message == 'the simulator refused the object: x'
    assert calls == [('prepare', 0.04, 0.4, 1.0, 'tripod')]    # the model's grasp
    result = Reproducer(_params(tmp_path), lambda: None, None, _link([], fresh=False),
                        '/hand_sim', {})(_request())
    assert result.message == 'no joint state from /hand_sim after the reset'


def test_an_internal_error_is_answered_and_the_loop_lets_go(tmp_path, monkeypatch):
    import graspil_ros.reproduction.service as service

    def boom(request, directory):
        raise RuntimeError('broken model file')
    monkeypatch.setattr(service, 'plan', boom)
    calls = []
    r = Reproducer(_params(tmp_path), lambda: None, None, _link(calls), '/hand_sim', {},
                   log=lambda m: None, warn=lambda m: None)
    result = r(_request())
    assert not result.success and 'internal error' in result.message
    assert calls == [('start', None)]
    assert 'internal error' in r(_request()).message      # the next call is served


def test_inbox_decodes_a_message_once_and_at_most_every_n_ticks():
    decoded = []
    inbox = Inbox({'contacts': lambda b: decoded.append(b) or b}, {'contacts': 4})
    assert inbox.fresh('contacts', 0) is None            # nothing yet
    inbox.put('contacts', b'a')
    assert inbox.fresh('contacts', 0) == b'a'
    assert inbox.fresh('contacts', 1) is None            # unchanged
    inbox.put('contacts', b'b')
    assert inbox.fresh('contacts', 2) is None            # changed, but not due
    assert inbox.fresh('contacts', 2, every_tick=True) == b'b'
    inbox.put('contacts', b'c')
    assert inbox.fresh('contacts', 6) == b'c'
    # lock-step (every_tick): every new message, also two within one tick (5 ms there:
    # until Dec 24 the second waited for the next tick, a moment set by the wall clock)
    for data in (b'd', b'e'):
        inbox.put('contacts', data)
        assert inbox.fresh('contacts', 6, every_tick=True) == data
    assert inbox.fresh('contacts', 6, every_tick=True) is None    # unchanged
    assert decoded == [b'a', b'b', b'c', b'd', b'e']


def test_divergences_are_read_from_the_simulators_status_only():
    def status(name, **values):
        return SimpleNamespace(name=name, values=[SimpleNamespace(key=k, value=v)
                                                  for k, v in values.items()])
    assert divergences_of(status('hand_sim: physics', blowups='3',
                                 last_blowup='joint speed')) == (3, 'joint speed')
    assert divergences_of(status('controller', blowups='3')) is None
    assert divergences_of(status('hand_sim: physics', blowups='n/a')) is None


def test_a_divergence_stops_the_reproduction_at_once():
    """A simulator that diverged was reset: the wait ends there, not at the trajectory's end."""
    import threading

    from graspil_ros.reproduction.session import ReproductionSession
    session = SimpleNamespace(event=threading.Event(), result='the result', aborted='')
    session.abort = lambda reason: setattr(session, 'aborted', reason)
    count = [0]
    stamps = iter(range(10**6))                 # the simulator keeps stepping

    def progress():
        count[0] += 1
        return next(stamps)
    finished = []
    diverged = lambda: count[0] >= 3           # noqa: E731 - reported at the third poll
    result = ReproductionSession.wait(session, progress, lambda: finished.append(1) or
                                      session.event.set(), stall=60.0, poll=0.001,
                                      diverged=diverged)
    assert result == 'the result' and finished == [1] and count[0] == 3
    assert 'divergence' in session.aborted
    # without one, a stepping simulator is waited for (here: until the loop sets the event)
    session2 = SimpleNamespace(event=threading.Event(), result='r2', aborted='')
    session2.abort = lambda reason: setattr(session2, 'aborted', reason)
    polls = [0]

    def progress2():
        polls[0] += 1
        if polls[0] == 20:
            session2.event.set()
        return polls[0]
    assert ReproductionSession.wait(session2, progress2, lambda: None, stall=60.0, poll=0.001,
                                    diverged=lambda: False) == 'r2'
    assert session2.aborted == ''


def test_the_service_stops_a_reproduction_when_the_simulator_diverges(tmp_path, monkeypatch):
    """Reproducer wires the simulator's divergence count to the wait: finish(), then say it."""
    import threading

    from graspil_ros.hand.layout import PINCH
    import graspil_ros.reproduction.service as service
    from graspil_ros.reproduction.session import ReproductionSession

    class Session:                  # the wait and the report of the real session
        wait = ReproductionSession.wait
        report_divergences = ReproductionSession.report_divergences

        def __init__(self, *args, **kwargs):
            self.aborted, self.result = '', None
            self.grasp = PINCH

        def abort(self, reason):
            self.aborted = reason

    monkeypatch.setattr(service, 'plan', lambda request, directory: (None, tmp_path / 'm.npz',
                                                                     'tension', PINCH))
    monkeypatch.setattr(service, 'ReproductionSession', Session)
    monkeypatch.setattr(service, 'NO_PROGRESS_S', 0.5)    # unwired, the stall would end it
    calls, started, stamps = [], threading.Event(), iter(range(10**6))

    def finish():
        s = calls[-1][1]
        s.result = {'success': True, 'message': f'failed: {s.aborted}', 'max_sigma': 0.0,
                    'mean_sigma': 0.0, 'contact_dt': 0.0, 'bag_path': '', 'grasp': 'pinch',
                    'links': ['thumb-index'], 'max_sigma_links': [0.0],
                    'mean_sigma_links': [0.0]}
        calls.append(('finish',))
        s.event.set()
    link = SimLink(prepare=lambda r, m, mu, g: '', wait_fresh=lambda timeout: True,
                   state=lambda: None, stamp=lambda: min(next(stamps), 5),
                   divergences=lambda: ((3, 'joint speed 81.6 rad/s') if started.is_set()
                                        else (2, 'earlier')),
                   start=lambda s: calls.append(('start', s)) or started.set(),
                   finish=finish)
    result = Reproducer(_params(tmp_path), lambda: None, None, link, '/hand_sim', {},
                        log=lambda m: None, warn=lambda m: None)(_request())
    assert [c[0] for c in calls] == ['start', 'finish']
    assert not result.success
    assert 'diverged 1 time(s)' in result.message and 'joint speed 81.6' in result.message
    assert 'stopped when the simulator reported a divergence' in result.message
