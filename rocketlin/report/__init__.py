"""rocketlin.report"""
