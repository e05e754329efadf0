"""rocketlin.design"""
