"""Figures and reports. Plots take results and return matplotlib figures; nothing is shown."""

from uvms.report.claims import Claim, Measured, evaluate_claims, thesis_claims
from uvms.report.figures import thesis_figures, write_run_figures
from uvms.report.reproduce import ReproductionSummary, write_reproduction

__all__ = [
    "Claim",
    "Measured",
    "thesis_claims",
    "evaluate_claims",
    "thesis_figures",
    "write_run_figures",
    "ReproductionSummary",
    "write_reproduction",
]
