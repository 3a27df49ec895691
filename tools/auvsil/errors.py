"""The error every input reader of auvsil raises for a file it cannot use."""


class ScenarioError(ValueError):
    """A scenario or grid file is missing or invalid; the message names file and key."""
