"""The numbers com_tool_ctrl and GripperStatus carry, with names for people.

The codes themselves are the gripper logic's (which keeps the spec's numbering); this
module only names them, and names unknown values instead of failing on them (a newer or
different component may send codes this client does not know).
"""
from gripper_logic import ERROR, Condition, Mode, Reason, Result

__all__ = ["ERROR", "Condition", "Mode", "Reason", "Result", "condition_name", "mode_name",
           "reason_name", "result_name"]


def _namer(enum_type, minus_one):
    def name(value):
        number = int(value)
        try:
            return enum_type(number).name
        except ValueError:
            return minus_one if number == ERROR and minus_one else "code %d" % number
    return name


mode_name = _namer(Mode, "ABNORMAL")
condition_name = _namer(Condition, "ABNORMAL")   # -1 is UNKNOWN, the spec's abnormal end
reason_name = _namer(Reason, "")
result_name = _namer(Result, "")
