"""Validation campaigns: a TOML file of runs, executed in parallel, resumable, with a report.

Pipeline, one module per step:

* :mod:`~exleaf.campaign.spec` reads and validates the campaign file (errors name the line);
* :mod:`~exleaf.campaign.expand` turns it into content-addressed runs and checks every input;
* :mod:`~exleaf.campaign.stages` is the stage registry (one stage per rung of the ladder);
* :mod:`~exleaf.campaign.tasks` holds what a worker executes;
* :mod:`~exleaf.campaign.runner` executes the runs on a ``concurrent.futures`` executor (a
  local process pool, or Dask) and writes each result atomically;
* :mod:`~exleaf.campaign.store` is the results folder and its table;
* :mod:`~exleaf.campaign.analysis` derives sensitivities; :mod:`~exleaf.campaign.report`
  writes the HTML report and the Markdown summary.

Command line: ``exleaf campaign run CAMPAIGN.toml`` and ``exleaf campaign report DIR``.
"""

from .expand import Plan, Run, expand
from .runner import ExecutorChoice, execute_plan, measure_throughput, run_campaign
from .spec import Campaign, CampaignError, load_campaign
from .stages import STAGES, Stage, register_stage
from .store import VOLATILE_COLUMNS, ResultStore

__all__ = [
    "Campaign",
    "CampaignError",
    "ExecutorChoice",
    "Plan",
    "ResultStore",
    "Run",
    "STAGES",
    "Stage",
    "VOLATILE_COLUMNS",
    "execute_plan",
    "expand",
    "load_campaign",
    "measure_throughput",
    "register_stage",
    "run_campaign",
]
