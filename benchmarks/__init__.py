"""Speed measurements, run on purpose (``make bench``), never as timing asserts in the tests."""
