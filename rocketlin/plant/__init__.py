"""rocketlin.plant"""
