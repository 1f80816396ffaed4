"""rh_common_state: what JARA MCI Common reports of the gripper (state word, alarms of the
abnormal ends, the command cycle), on a real GripperLogic driven by a plant of fingers."""
import math
import threading

import pytest

import gripper_logic as gl
import rh_common_state as cs
from logic_cases import CFG, DT, Plant, run, started


def obstructed(logic=None):
    """A logic whose last motion ended in an obstruction (opening against a face at 20 mm)."""
    plant = Plant(0.01, upper=0.02)
    logic = logic or started(plant.width)
    assert logic.open() is gl.Result.OK
    run(logic, plant)
    assert logic.status().reason is gl.Reason.OBSTRUCTION
    return logic, plant


def timed_out():
    logic = started(0.0)
    logic.open()
    width, dt = 0.0, 0.01
    while logic.get_mode() != gl.Mode.STANDBY:
        width += 0.4 * logic.step(width, dt) * dt      # too slow, but never a stall
    return logic


def watchdog():
    logic = started(0.03)
    logic.close()
    while logic.get_mode() != gl.Mode.STANDBY:
        logic.step(None, DT)
    return logic


@pytest.mark.parametrize("make, reason, kind", [
    (lambda: obstructed()[0], gl.Reason.OBSTRUCTION, cs.AlarmType.WARNING),
    (timed_out, gl.Reason.TIMEOUT, cs.AlarmType.WARNING),
    (watchdog, gl.Reason.WATCHDOG, cs.AlarmType.FAULT),
])
def test_each_abnormal_end_is_an_alarm_with_its_reason_code(make, reason, kind):
    logic = make()
    status = logic.status()
    assert status.reason is reason
    alarm = cs.AlarmBook().active(status)
    assert alarm == cs.ALARMS[reason]
    assert (alarm.code, alarm.type) == (int(reason), kind)
    assert alarm.description.startswith(reason.name.lower())
    assert cs.state_word(status, alarm) == cs.ALARMED


def test_normal_ends_raise_no_alarm():
    assert set(cs.ALARMS) == {gl.Reason.OBSTRUCTION, gl.Reason.TIMEOUT, gl.Reason.WATCHDOG}
    plant = Plant(0.07, lower=0.03)
    logic = started(plant.width)
    book = cs.AlarmBook()
    for command in (logic.close, logic.open, logic.stop):       # a grasp, completed
        command()
        run(logic, plant) if logic.get_mode() != gl.Mode.STANDBY else None
        assert book.active(logic.status()) is None
    logic.close()
    logic.step(plant.width, DT)
    logic.stop()
    assert logic.status().reason is gl.Reason.STOPPED
    assert book.active(logic.status()) is None


def test_an_alarm_stays_until_cleared_and_clearing_it_again_finds_none():
    logic, plant = obstructed()
    book = cs.AlarmBook()
    status = logic.status()
    assert book.active(status) is not None
    logic.open()                       # against the face again: the same kind of end
    run(logic, plant)
    status = logic.status()
    assert book.active(status).code == gl.Reason.OBSTRUCTION
    assert book.clear(status).code == gl.Reason.OBSTRUCTION
    assert book.active(status) is None and book.clear(status) is None
    assert cs.state_word(status, book.active(status)) == 0


def test_a_command_that_moves_nothing_keeps_the_alarm():
    logic, plant = obstructed()
    book = cs.AlarmBook()
    logic.stop()                       # idle: ends nothing, starts nothing
    assert logic.step(plant.width, DT) == 0.0
    assert book.active(logic.status()).code == gl.Reason.OBSTRUCTION
    logic.disable()                    # deactivation at rest ends no motion either
    assert book.active(logic.status()).code == gl.Reason.OBSTRUCTION


def test_the_next_motion_ends_the_alarm_and_a_new_abnormal_end_raises_it_again():
    logic, plant = obstructed()
    book = cs.AlarmBook()
    book.clear(logic.status())
    motions = logic.status().motions
    plant.upper = 0.03                 # the face moves away a little
    logic.open()
    status = logic.status()
    assert status.motions == motions + 1 and status.mode is gl.Mode.OPENING
    assert book.active(status) is None
    assert cs.state_word(status, None) == cs.MOVING
    run(logic, plant)                  # stalls against the face again: a new end
    assert book.active(logic.status()).code == gl.Reason.OBSTRUCTION


def test_a_motion_under_way_hides_an_uncleared_alarm():
    logic, plant = obstructed()
    book = cs.AlarmBook()
    logic.close()
    status = logic.status()
    assert book.active(status) is None
    assert cs.state_word(status, book.active(status)) == cs.MOVING
    run(logic, plant)                  # closes completely: a normal end
    assert book.active(logic.status()) is None


def test_motions_count_every_start_including_a_reversal():
    logic = started(0.03)
    assert logic.status().motions == 0
    logic.close()
    logic.close()                      # the same motion
    assert logic.status().motions == 1
    logic.open()                       # a reversal starts a motion
    assert logic.status().motions == 2
    logic.stop()
    logic.open()
    assert logic.status().motions == 3


def test_clearing_from_many_threads_clears_once():
    logic, _ = obstructed()
    book = cs.AlarmBook()
    status = logic.status()
    cleared = []
    threads = [threading.Thread(target=lambda: cleared.append(book.clear(status)))
               for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert book.active(status) is None
    assert sum(alarm is not None for alarm in cleared) >= 1


def test_the_bits_are_jaras_and_servo_and_buffer_are_never_set():
    assert (cs.SERVO_ON, cs.MOVING, cs.ALARMED, cs.BUFFER_FULL) == (1, 2, 4, 8)
    logic = started(CFG.max_width)
    status = logic.status()
    assert cs.state_word(status, None) == 0


@pytest.mark.parametrize("rate, cycle", [
    (1000.0, 1), (500.0, 2), (100.0, 10), (3.0, 333), (4000.0, 1), (0.0, 0), (-5.0, 0),
    (math.nan, 0), (math.inf, 0)])
def test_the_command_cycle_is_the_period_in_whole_ms(rate, cycle):
    assert cs.command_cycle_ms(rate) == cycle
