"""rocketlin.blocks"""
