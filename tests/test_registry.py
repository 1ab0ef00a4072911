"""One registry per concept: every stepper name anywhere comes from the C core's stepper
table (csrc/model.c), as SciPy's METHODS dict is the one list of its solvers."""
import pathlib
import re

from zener import cli, engine, periodic
from zener._solvers import binding

ROOT = pathlib.Path(__file__).parent.parent


def test_the_table_lists_each_stepper_once_with_its_properties():
    table = binding.STEPPERS
    assert tuple(table) + ("auto",) == engine.METHODS and len(set(engine.METHODS)) == len(table) + 1
    assert table["rkf45"] == {"explicit": True, "jacobian": False, "order": 5, "native": False}
    assert table["dop853"]["order"] == 8 and table["dop853"]["explicit"]
    assert table["bsimp"]["jacobian"] and not table["bsimp"]["explicit"]
    assert table["rodas5p"] == {"explicit": False, "jacobian": True, "order": 5, "native": True}
    assert {m for m, row in table.items() if row["native"]} == {"dop853", "rodas5p"}
    jacobian = {m for m, row in table.items() if row["jacobian"]}
    assert jacobian == {"rk4imp", "bsimp", "msbdf", "rodas5p"}
    assert binding.EXPLICIT_METHODS == tuple(m for m, row in table.items() if row["explicit"])
    assert binding.lib.zener_method_order(len(engine.METHODS)) == 0  # past the end: no stepper


def test_the_command_line_offers_exactly_the_tables_methods():
    sweep = next(a for a in cli.build_parser()._subparsers._group_actions[0].choices["sweep"]
                 ._actions if "--method" in a.option_strings)
    assert tuple(sweep.choices) == engine.METHODS


def test_the_periodic_solvers_take_the_explicit_rows():
    for m in engine.METHODS:
        try:
            periodic.solve(1.0, periodic.Params(3.0, 0.1), method=m, max_iter=1)
        except ValueError as e:
            assert m not in binding.EXPLICIT_METHODS and "method must be one of" in str(e)
        else:
            assert m in binding.EXPLICIT_METHODS


def test_the_fuzzers_name_no_stepper_themselves():
    """They draw methods from the table (zener_method_name, zener_method_explicit)."""
    names = "|".join(re.escape(m) for m in binding.STEPPERS)
    for path in sorted((ROOT / "csrc" / "tests").glob("fuzz*.c")):
        text = path.read_text()
        assert not re.search(rf'"({names})"', text), path.name
        assert not re.search(r"ZENER_(RKF45|RKCK|RK8PD|RK4|RK2|RK4IMP|BSIMP|MSADAMS|MSBDF|DOP853)\b",
                             text), path.name
