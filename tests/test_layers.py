"""The package's layers (CONTRIBUTING.md): which module may import which, and the public
names that stay importable while the implementation moves between folders."""
import ast
import importlib
import pathlib

import pytest

import zener

PACKAGE = pathlib.Path(zener.__file__).parent
#: The private subpackages, lowest first; a module may import its own folder and lower ranks.
RANKS = {"_base": 0, "_output": 0, "_analytic": 1, "_solvers": 2, "_studies": 3, "_plot": 4}
#: The public faces, the command and the namespace sit above every layer.
TOP = 5
#: The compiled C core: only the binding talks to it.
CORE, CORE_USER = "zener._core", "zener._solvers.binding"

#: Every public name of every public module at c314d29, before the layers moved into folders
#: (``dir()`` without underscored names, imported modules and objects of other packages).
PUBLIC_NAMES = {
    "zener": ["Params", "SweepResult", "TimeSeries", "__version__", "compare", "design", "engine",
              "grid", "hb", "hbm", "linear", "optimum", "params", "periodic", "simulate",
              "stability", "sweep"],
    "zener.linear": ["ISOLATION_FREQUENCY_SPRING_DAMPER", "asymptote", "denominator_terms",
                     "invariant_point", "isolation_frequency", "isolation_frequency_bounds",
                     "magnitude", "optimal_damping", "phase", "relative_invariant_point",
                     "relative_transmissibility", "transmissibility"],
    "zener.hbm": ["BRACKET_STEPS", "DOUBLE_ROOT_TOL", "FOLD_BISECTIONS", "FOLD_SCAN_MAX",
                  "HARMONIC_CUBIC", "NEWTON_STEPS", "ROOT_RTOL", "ROOT_ULPS", "Response",
                  "TRACE_DIRECTIONS", "TRACE_HALVINGS", "amplitudes", "backbone",
                  "bracketed_newton", "closed_form", "coefficients", "cubic_roots", "depressed",
                  "depressed_roots", "determinant", "discriminant", "folds",
                  "frequency_coefficients", "newton", "residual", "response", "response_at",
                  "response_curves", "scaled_discriminant", "slope", "trace"],
    "zener.stability": ["DAMPING_LIMITS", "STABILITY_U2", "STABILITY_U4", "boundary",
                        "determinant", "limit_boundaries", "unstable"],
    "zener.optimum": ["CUSP_BISECTIONS", "CUSP_DECADES", "CUSP_GRID_PER_DECADE", "CUSP_PARAMETERS",
                      "Cusps", "cost", "cusps", "discriminant_map", "invariant_point",
                      "jump_free_range", "optimal_damping", "optimal_damping_bruteforce", "peak"],
    "zener.periodic": ["ATOL", "BRANCHES", "Branch", "DS", "DS_MAX", "DS_MIN", "ESCAPE_FACTOR",
                       "MAX_CAPACITY", "MAX_ITER", "MAX_POINTS", "MAX_SPECIAL", "MAX_TURN",
                       "N_HARMONICS", "Params", "PeriodicResult", "RTOL", "SPECIAL_KINDS",
                       "STATUSES", "STEPS_PER_PERIOD", "SpecialPoints", "TOL", "Tables",
                       "continuation", "ffi", "solve"],
    "zener.hb": ["AUTO_TOL", "BRANCHES", "Branch", "DS", "DS_MAX", "DS_MIN", "H", "HBResult",
                 "H_AUTO", "MAX_CAPACITY", "MAX_ITER", "MAX_POINTS", "MAX_SPECIAL", "MAX_TURN",
                 "Params", "PeriodicResult", "STATUSES", "SpecialPoints", "TOL", "continuation",
                 "ffi", "solve"],
    "zener.compare": ["FIG18_AGREEMENT_OMEGA", "FIG18_BANDS", "FIG18_GAMMAS", "FIG18_OMEGA",
                      "FIG18_PARAMS", "FIG18_XI0", "Fig18Data", "HBConvergence",
                      "HB_CONVERGENCE_H", "HB_CONVERGENCE_OMEGA", "HB_CONVERGENCE_RANGE",
                      "HYSTERESIS", "Params", "SETTLED", "exact_hbm_gap", "fig18_agreement",
                      "fig18_data", "hb_convergence", "hysteresis_range", "nearest_branch"],
    "zener.design": ["Branch", "DS", "DS_MAX", "DS_MIN", "DesignMap", "FoldCurve",
                     "GRADIENT_STEP", "HESSIAN_STEP", "JumpFree", "MAX_CAPACITY", "MAX_POINTS",
                     "MAX_SPECIAL", "MAX_TURN", "OBJECTIVES", "OPTIMUM_ITER", "OPTIMUM_NOISE",
                     "OPTIMUM_TOL", "Optimum", "PARAMETERS", "Params", "START_FACTORS",
                     "SpecialPoints", "branch_arrays", "ffi", "fold_curve", "jump_free",
                     "jump_map", "optimum_damping", "optimum_map"],
    "zener.engine": ["ATOL", "AUTO_STIFFNESS", "COORDINATES", "DIRECTIONS", "ESCAPE_FACTOR",
                     "MAX_SAMPLES", "MAX_STEPS", "METHODS", "OMEGA_MAX", "Params", "RTOL",
                     "SAMPLES_PER_PERIOD", "STATUSES", "SweepResult", "T_END", "Tables",
                     "TimeSeries", "WINDOW", "auto_method", "ffi", "simulate", "sweep"],
    "zener.grid": ["AXES", "BLOCK", "CLUSTER_THREADS", "COST_ALPHA", "DEFAULT", "DIGEST",
                   "DIGEST_MISSING", "LOCK_SUFFIX", "PENDING_ATTR", "Params", "REPORT_TASKS",
                   "RETRIES", "STATUS_MISSING", "STATUS_NAMES", "STORE_ATTR", "STORE_FORMAT",
                   "StoreDamageWarning", "StoreLockedError", "check", "grid"],
    "zener.figures": ["EXTRA_FIGURES", "FIG18_GAMMAS", "FIG18_XI0", "FIGURES", "Fig18Data",
                      "INVARIANT_STYLE", "LINEAR_STYLE", "PAPER_XI0_OPT", "Params",
                      "STABLE_STYLE", "UNSTABLE_STYLE", "ZOOM_MARGIN", "fig10", "fig11", "fig12",
                      "fig13", "fig14", "fig15", "fig16", "fig17", "fig18", "fig2", "fig3",
                      "fig4", "fig5", "fig6", "fig7", "fig8", "fig9", "figdesign", "fighb",
                      "figure", "pyplot"],
    "zener.cli": ["DESCRIPTION", "DESIGN_EPILOG", "EXIT_BUSY", "EXIT_INTERRUPTED",
                  "EXIT_TERMINATED", "EXIT_USAGE", "FIGURE_DPI", "FIGURE_FORMATS", "GRID_EPILOG",
                  "GRID_RANGES", "HB_EPILOG", "Params", "SWEEP_EPILOG", "Terminated",
                  "add_design_parser", "add_figure_parsers", "add_grid_parser", "add_hb_parser",
                  "add_integration_options", "add_isolator_options", "attach_dash_values",
                  "build_parser", "fig18_csv_paths", "figure_name", "format_agreement",
                  "format_folds", "main", "parse_harmonics", "parse_omega", "parse_range",
                  "run_design", "run_figure", "run_figures", "run_grid", "run_hb", "run_sweep",
                  "write_csv", "wrote"],
    "zener.params": ["Params", "SQUARE_MAX"],
}


def _module_name(path: pathlib.Path) -> str:
    parts = ("zener",) + path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _is_module(name: str) -> bool:
    return name in MODULES or name == CORE


def _imports(name: str, path: pathlib.Path):
    """``(imported module, names taken from it, line)`` for every import of a module, lazy
    ones inside functions included; ``from pkg import mod`` counts as importing ``pkg.mod``."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield alias.name, (), node.lineno
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                base = f"{anchor}.{base}" if base else anchor
            for alias in node.names:
                if _is_module(f"{base}.{alias.name}"):
                    yield f"{base}.{alias.name}", (), node.lineno
                else:
                    yield base, (alias.name,), node.lineno


def _rank(name: str) -> tuple:
    """``(folder, rank)`` of a module of the package."""
    parts = name.split(".")
    if len(parts) > 2 and parts[1] in RANKS:
        return parts[1], RANKS[parts[1]]
    return None, TOP


def _zener_imports():
    for name, path in MODULES.items():
        for target, names, line in _imports(name, path):
            if target == "zener" or target.startswith("zener."):
                yield name, target, names, f"{path.relative_to(PACKAGE.parent)}:{line}"


def test_every_module_of_the_package_imports():
    for name in MODULES:
        importlib.import_module(name)
    assert {"zener._base.checks", "zener._solvers.binding", "zener._plot.figures"} <= set(MODULES)


def _layer_violations(edges) -> list:
    """The imports ``(module, imported, where)`` that break the layer rule."""
    wrong = []
    for name, target, where in edges:
        if target == CORE:
            if name != CORE_USER:
                wrong.append(f"{where}: {name} imports the C core (only {CORE_USER} may)")
            continue
        (folder, rank), (target_folder, target_rank) = _rank(name), _rank(target)
        if folder is not None and target_folder != folder and target_rank >= rank:
            wrong.append(f"{where}: {name} (layer {folder}) imports {target}")
    return wrong


def test_no_layer_imports_a_higher_or_a_sibling_layer():
    edges = [(name, target, where) for name, target, _, where in _zener_imports()]
    assert len(edges) > 50 and _layer_violations(edges) == []


def test_the_layer_rule_catches_upward_sideways_and_core_imports():
    bad = [("zener._analytic.linear", "zener._solvers.engine", "a"),   # upward
           ("zener._output.files", "zener._base.checks", "b"),        # sideways, same rank
           ("zener._studies.grid", "zener._core", "c")]               # the core, not the binding
    good = [("zener._solvers.engine", "zener._analytic.linear", "d"),
            ("zener._solvers.binding", "zener._core", "e"), ("zener.cli", "zener._plot.figures", "f")]
    assert len(_layer_violations(bad)) == 3 and _layer_violations(good) == []


def test_no_module_takes_a_private_name_of_another():
    wrong = [f"{where}: {name} takes {target}.{n}"
             for name, target, names, where in _zener_imports() for n in names
             if n.startswith("_") and not n.startswith("__") and target != name]
    # attribute access on an imported module of the package: `binding._names(...)`
    for name, path in MODULES.items():
        tree = ast.parse(path.read_text())
        modules = {alias.asname or alias.name for node in ast.walk(tree)
                   if isinstance(node, ast.ImportFrom) for alias in node.names
                   if node.level or (node.module or "").startswith("zener")}
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                    and node.value.id in modules and node.attr.startswith("_") \
                    and not node.attr.startswith("__"):
                wrong.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: {name} uses "
                             f"{node.value.id}.{node.attr}")
    assert wrong == []


def test_the_import_graph_has_no_cycle():
    graph = {}
    for name, target, _, _ in _zener_imports():
        if target in MODULES and target != name:
            graph.setdefault(name, set()).add(target)
    done, path = set(), []

    def visit(node):
        if node in path:
            raise AssertionError("import cycle: " + " -> ".join(path[path.index(node):] + [node]))
        if node in done:
            return
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            visit(nxt)
        path.pop()
        done.add(node)

    for node in sorted(graph):
        visit(node)


@pytest.mark.parametrize("module", sorted(PUBLIC_NAMES))
def test_every_public_name_of_before_the_move_is_still_importable(module):
    mod = importlib.import_module(module)
    assert [n for n in PUBLIC_NAMES[module] if not hasattr(mod, n)] == []


def test_the_public_faces_are_their_implementations_names():
    """zener.hbm.response is zener._analytic.single_harmonic.response: one object, two paths."""
    from zener import hb, hbm, periodic
    from zener._analytic import single_harmonic
    from zener._solvers import harmonic_balance, shooting
    assert hbm.response is single_harmonic.response and hbm.__doc__ == single_harmonic.__doc__
    assert hb.solve is harmonic_balance.solve and periodic.Branch is shooting.Branch
