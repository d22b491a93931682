"""Same file name as folder/motionblur.py: loading both folders is a name clash."""
