"""Import JSBSim aircraft files as longitudinal trimopt models (``load_model("jsbsim:c172x")``).

See ``docs/jsbsim.md`` for what the importer translates, what it assumes (flat
non-rotating Earth, constant g, symmetric flight, attached flow) and how it was validated
against JSBSim itself.
"""

from trimopt.io.jsbsim.catalog import (
    jsbsim_aircraft_dir,
    jsbsim_aircraft_names,
    jsbsim_aircraft_path,
    load_jsbsim,
    survey_jsbsim,
)

__all__ = ["load_jsbsim", "jsbsim_aircraft_dir", "jsbsim_aircraft_names",
           "jsbsim_aircraft_path", "survey_jsbsim"]
