"""Ensembles and parameter sweeps of independent tasks on dask.distributed."""

from compare.sweep.builtin import KINDS
from compare.sweep.kinds import Kind, Param
from compare.sweep.plan import Plan, Task, load_plan, parse_plan, task_seed
from compare.sweep.runner import SweepResult, connect, run_sweep
from compare.sweep.stats import convergence_orders, plot_ensemble, summarise, write_orders, write_summary
from compare.sweep.table import read_table, write_table

__all__ = [
    "KINDS",
    "Kind",
    "Param",
    "Plan",
    "SweepResult",
    "Task",
    "connect",
    "convergence_orders",
    "load_plan",
    "parse_plan",
    "plot_ensemble",
    "read_table",
    "run_sweep",
    "summarise",
    "task_seed",
    "write_orders",
    "write_summary",
    "write_table",
]
