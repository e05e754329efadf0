"""rocketlin.dispersions"""
