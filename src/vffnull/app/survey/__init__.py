"""``vffnull survey``: avoidance on every arm chain, with the field on and off.

:func:`compute_arm_chains` finds a robot's arm chains, :func:`compute_survey_case` builds a
chain's scenario (scaled by the arm's length and mass), :func:`survey_chain` runs it with the
field on and off into a :class:`SurveyRow`, :func:`format_table` makes the table and
:func:`survey_command` is the command (:mod:`.command`).
"""

from vffnull.app.survey.case import SurveyCase, compute_survey_case
from vffnull.app.survey.chains import ArmChain, compute_arm_chains
from vffnull.app.survey.command import run_survey, survey_command
from vffnull.app.survey.row import SurveyOptions, SurveyRow, survey_chain
from vffnull.app.survey.table import format_table

__all__ = [
    "ArmChain",
    "SurveyCase",
    "SurveyOptions",
    "SurveyRow",
    "compute_arm_chains",
    "compute_survey_case",
    "format_table",
    "run_survey",
    "survey_chain",
    "survey_command",
]
