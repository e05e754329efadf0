"""Vehicle data: load, validate, convert units and axes; the frozen data model."""
