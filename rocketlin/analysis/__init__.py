"""rocketlin.analysis"""
