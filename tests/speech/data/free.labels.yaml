# Labels of a simulated recording (mother sim). Frame ranges are inclusive frame indices
# (= recording order; sequence numbers equal indices). segments: phonemes (espeak-ng
# French mnemonics, '_' = rest) or postures; center = the labelled central frame.
# words: the utterance's words (VCV stimuli) when the script is an utterance.
scene: free
fps: 25
frames: 169
segments:
  - {name: "_", first_frame: 0, last_frame: 7, center: 3}
  - {name: "i", first_frame: 8, last_frame: 11, center: 9}
  - {name: "l", first_frame: 12, last_frame: 13, center: 12}
  - {name: "a", first_frame: 14, last_frame: 17, center: 15}
  - {name: "p", first_frame: 18, last_frame: 20, center: 19}
  - {name: "u", first_frame: 21, last_frame: 24, center: 22}
  - {name: "f", first_frame: 25, last_frame: 26, center: 25}
  - {name: "E", first_frame: 27, last_frame: 30, center: 28}
  - {name: "r", first_frame: 31, last_frame: 33, center: 32}
  - {name: "l", first_frame: 34, last_frame: 35, center: 34}
  - {name: "a", first_frame: 36, last_frame: 39, center: 37}
  - {name: "t", first_frame: 40, last_frame: 42, center: 41}
  - {name: "u", first_frame: 43, last_frame: 46, center: 44}
  - {name: "r", first_frame: 47, last_frame: 48, center: 47}
  - {name: "t", first_frame: 49, last_frame: 51, center: 50}
  - {name: "Y", first_frame: 52, last_frame: 55, center: 53}
  - {name: "l", first_frame: 56, last_frame: 57, center: 56}
  - {name: "a", first_frame: 58, last_frame: 61, center: 59}
  - {name: "k", first_frame: 62, last_frame: 64, center: 63}
  - {name: "_", first_frame: 65, last_frame: 71, center: 68}
  - {name: "e", first_frame: 72, last_frame: 75, center: 73}
  - {name: "l", first_frame: 76, last_frame: 78, center: 77}
  - {name: "a", first_frame: 79, last_frame: 82, center: 80}
  - {name: "s", first_frame: 83, last_frame: 84, center: 83}
  - {name: "E", first_frame: 85, last_frame: 88, center: 86}
  - {name: "l", first_frame: 89, last_frame: 91, center: 90}
  - {name: "p", first_frame: 92, last_frame: 93, center: 92}
  - {name: "W", first_frame: 94, last_frame: 97, center: 95}
  - {name: "r", first_frame: 98, last_frame: 100, center: 99}
  - {name: "s", first_frame: 101, last_frame: 102, center: 101}
  - {name: "a", first_frame: 103, last_frame: 106, center: 104}
  - {name: "f", first_frame: 107, last_frame: 109, center: 108}
  - {name: "i", first_frame: 110, last_frame: 113, center: 111}
  - {name: "y", first_frame: 114, last_frame: 117, center: 115}
  - {name: "_", first_frame: 118, last_frame: 124, center: 121}
  - {name: "k", first_frame: 125, last_frame: 127, center: 126}
  - {name: "i", first_frame: 128, last_frame: 131, center: 129}
  - {name: "a", first_frame: 132, last_frame: 135, center: 133}
  - {name: "p", first_frame: 136, last_frame: 137, center: 136}
  - {name: "r", first_frame: 138, last_frame: 140, center: 139}
  - {name: "i", first_frame: 141, last_frame: 144, center: 142}
  - {name: "l", first_frame: 145, last_frame: 146, center: 145}
  - {name: "E", first_frame: 147, last_frame: 150, center: 148}
  - {name: "k", first_frame: 151, last_frame: 153, center: 152}
  - {name: "l", first_frame: 154, last_frame: 155, center: 154}
  - {name: "e", first_frame: 156, last_frame: 159, center: 157}
  - {name: "_", first_frame: 160, last_frame: 167, center: 163}
words:
  - {name: "il", first_frame: 8, last_frame: 13, center: 10}
  - {name: "a", first_frame: 14, last_frame: 17, center: 15}
  - {name: "pu", first_frame: 18, last_frame: 24, center: 21}
  - {name: "fEr", first_frame: 25, last_frame: 33, center: 29}
  - {name: "la", first_frame: 34, last_frame: 39, center: 36}
  - {name: "tur", first_frame: 40, last_frame: 48, center: 44}
  - {name: "tY", first_frame: 49, last_frame: 55, center: 52}
  - {name: "lak", first_frame: 56, last_frame: 64, center: 60}
  - {name: "e", first_frame: 72, last_frame: 75, center: 73}
  - {name: "la", first_frame: 76, last_frame: 82, center: 79}
  - {name: "sEl", first_frame: 83, last_frame: 91, center: 87}
  - {name: "pWr", first_frame: 92, last_frame: 100, center: 96}
  - {name: "sa", first_frame: 101, last_frame: 106, center: 103}
  - {name: "fiy", first_frame: 107, last_frame: 117, center: 112}
  - {name: "ki", first_frame: 125, last_frame: 131, center: 128}
  - {name: "a", first_frame: 132, last_frame: 135, center: 133}
  - {name: "pri", first_frame: 136, last_frame: 144, center: 140}
  - {name: "lE", first_frame: 145, last_frame: 150, center: 147}
  - {name: "kle", first_frame: 151, last_frame: 159, center: 155}
