"""Example vehicles shipped with rocketlin (installed as ``rocketlin._vehicles``; see rocketlin.examples)."""
