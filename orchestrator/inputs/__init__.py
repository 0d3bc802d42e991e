"""What a ride is made of: scenario files, speed profiles and route scenarios.
"""
