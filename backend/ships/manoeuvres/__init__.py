"""Standard manoeuvres (turning circle, zig-zag, initial turning, pull-out, spiral) and the IMO criteria.

``metrics`` measures any trajectory, ``runs`` drives the vessel models, ``criteria`` holds MSC.137(76).
"""

from backend.ships.manoeuvres.criteria import Criterion
from backend.ships.manoeuvres.runs import KINDS, ManoeuvreError, Outcome, Report, Setup, run, standard_report

__all__ = ["KINDS", "Criterion", "ManoeuvreError", "Outcome", "Report", "Setup", "run", "standard_report"]
