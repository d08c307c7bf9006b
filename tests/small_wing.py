"""The coarsened wing the small studies of these tests run on: element sizes [mm] of
``[mesh]`` well above the coarse preset's, so that a whole study takes seconds."""

MESH = {"shell_element_size_mm": 80, "span_element_size_mm": 80,
        "actuator_element_size_mm": 30, "middle_element_size_mm": 25,
        "middle_span_element_size_mm": 90}
