"""rocketlin.loops"""
