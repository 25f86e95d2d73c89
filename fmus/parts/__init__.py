"""The models' parts: airframe constants, guidance helpers, the image sensor."""
