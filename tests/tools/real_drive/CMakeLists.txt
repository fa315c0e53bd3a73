# The recorded drive (tests/data/real) through the replay as a user runs it:
# its own vehicle file, whole and from its middle, scored by betamu-eval's
# recorded-drive metrics (four replays of 275 s in process: over 30 s on two
# shared cores, so slow).
betamu_add_cpputest(test_real_drive SOURCES test_real_drive.cpp
                    LIBS betamu_replay betamu_canlog betamu_config betamu_eval LABELS slow)
