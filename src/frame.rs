//! Tracker vectors to the impact frame of DESIGN §2.
