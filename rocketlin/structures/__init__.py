"""rocketlin.structures"""
