"""rocketlin.plot"""
