"""From a case to a tuned gain schedule: analysis inputs, schedule, ROSCO parameters, batch."""
