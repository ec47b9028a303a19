# The fourth, fifth and seventh rounds' fine-tunings of it_robust_from_scratch (docs/results/robustness.md):
# paper p_x against the false alarm's |p|, coloured by the pitch at the shot.
#   gnuplot docs/figures/robust_front.gp      (from the repository root; writes docs/figures/robust_front.png)
# The rows are the table's (suite, seed 777, 32 episodes); the three labelled points are from the same section.
$runs << EOD
# run pitch_deg paper_p_x_m false_alarm_m
Z15 26.4 0.033 0.237
Z12 27.3 0.044 0.295
E3 24.9 0.052 0.216
Z4 24.8 0.053 0.218
Z11 23.2 0.058 0.218
E2 20.7 0.06 0.158
E1 24.2 0.063 0.232
S3 20.4 0.063 0.163
A2 18.4 0.065 0.119
B9 20.4 0.068 0.148
B6 21.0 0.068 0.176
A8 21.0 0.067 0.168
Z9 22.0 0.069 0.184
A7 20.0 0.072 0.152
Z14 18.1 0.074 0.127
Z13 19.4 0.074 0.153
E4 18.0 0.075 0.137
E6 16.4 0.075 0.121
Z1 18.1 0.077 0.128
A1 22.8 0.078 0.18
B8 16.3 0.082 0.133
Z5 16.3 0.083 0.109
Z16 16.7 0.086 0.103
Z3 15.6 0.087 0.115
Z7 15.3 0.087 0.106
Z8 17.7 0.087 0.141
A10 13.8 0.089 0.094
A4 17.4 0.091 0.136
E5 15.9 0.094 0.103
A5 14.2 0.096 0.095
Z6 15.3 0.101 0.122
S1 13.8 0.112 0.085
B7 13.5 0.111 0.097
Z2 13.7 0.117 0.084
Z10 13.4 0.125 0.078
B4 9.3 0.132 0.07
A6 11.2 0.127 0.068
A9 10.5 0.137 0.051
A3 9.7 0.143 0.068
S2 9.0 0.149 0.061
B5 7.2 0.152 0.045
S4 6.2 0.176 0.133
EOD
$teacher << EOD
# the fifth round (it_aim as a teacher), the runs that lose no episode: run pitch_deg paper_p_x_m false_alarm_m
T3 2.1 0.089 0.085
T3s2 2.3 0.084 0.092
T3s3 1.8 0.087 0.091
T4 -1.7 0.102 0.088
T13 0.9 0.091 0.089
T7 2.4 0.088 0.087
T9 1.3 0.089 0.090
T10 0.0 0.100 0.082
T11 1.0 0.097 0.085
E1 3.8 0.080 0.089
W1 -1.1 0.097 0.095
W2 1.0 0.097 0.095
W3 0.5 0.097 0.090
Tz 2.6 0.080 0.092
Wz 2.0 0.094 0.101
P1 7.2 0.078 0.089
P2 8.1 0.087 0.083
P3 10.6 0.075 0.095
P4 4.4 0.100 0.080
P5 9.4 0.089 0.098
P6 11.9 0.086 0.106
H2 11.5 0.097 0.100
G1 16.0 0.069 0.180
G2 14.0 0.075 0.137
R3 23.3 0.062 0.216
R4 20.8 0.075 0.186
EOD
$seventh << EOD
# the seventh round, as trained, 6 or 8 rad/s: run pitch_deg paper_p_x_m false_alarm_m
XR6s1 12.1 0.092 0.063
XR6s2 15.5 0.087 0.082
XR8s1 7.3 0.095 0.059
XR6k5s1 13.9 0.082 0.073
XR8k3s1 9.6 0.082 0.054
XR8k3f1s1 21.8 0.058 0.100
XR6k3f1s1 22.2 0.053 0.118
XR6k3f05s1 20.4 0.058 0.098
XR6k3s1 19.3 0.053 0.089
XR6k3s2 14.5 0.078 0.098
EOD
$trimmed << EOD
# the seventh round, trimmed at hover, 6 or 8 rad/s: run pitch_deg paper_p_x_m false_alarm_m
TXR6s1 14.2 0.068 0.072
TXR8k3s1 11.1 0.066 0.063
TXR6k3f1s1 25.1 0.028 0.154
TXR6k3f05s1 20.9 0.048 0.107
TXR6k3s1 22.1 0.033 0.107
TXR6k3s2 17.2 0.066 0.132
TXR6k3s3 8.1 0.122 0.033
EOD
$trimmed3 << EOD
# the seventh round, X1 and A2 (3 rad/s) trimmed at hover: run pitch_deg paper_p_x_m false_alarm_m
TX1s1 29.8 0.026 0.329
TA2s1 22.4 0.046 0.196
TX1s2 18.0 0.086 0.134
TX1s3 14.3 0.114 0.090
EOD
$shipped << EOD
# name paper_p_x_m false_alarm_m
"it_robust (shipped)" 0.033 0.107
EOD
$others << EOD
# name paper_p_x_m false_alarm_m
it_robust_from_scratch 0.067 0.182
it_aim 0.056 0.107
"aim stage 3" 0.086 0.069
EOD
set terminal pngcairo size 1000,700 font 'Sans,11' linewidth 1.5
set output 'docs/figures/robust_front.png'
set title "fine-tunings of it_robust_from_scratch: paper protocol against a false alarm (none loses an episode)" noenhanced
set xlabel 'paper protocol p_x (m)'
set ylabel 'false alarm ||p|| (m)'
set cblabel 'pitch at the shot (deg)'
set palette defined (0 '#2c7bb6', 0.5 '#ffffbf', 1 '#d7191c')
set grid
set key top right
set xrange [0:0.2]
set yrange [0:0.34]
set object 1 rect from 0,0 to 0.05,0.15 fc rgb '#c7e9c0' fs solid 0.5 noborder behind
set label 1 'both targets' at 0.004,0.14 tc rgb '#238b45'
set cbrange [-2:28]
plot $runs using 3:4:2 with points pt 7 ps 1.6 lc palette title '42 fine-tunings (seed, share, lead error, effort, aim term, epochs)', \
     $teacher using 3:4:2 with points pt 9 ps 1.9 lc palette title '26 with it\_aim as a teacher (fifth round)', \
     $trimmed3 using 3:4:2 with points pt 11 ps 1.9 lc palette title 'seventh round: 3 rad/s, trimmed at hover', \
     $seventh using 3:4:2 with points pt 5 ps 1.6 lc palette title 'seventh round: 6–8 rad/s, as trained', \
     $trimmed using 3:4:2 with points pt 13 ps 2.2 lc palette title 'seventh round: 6–8 rad/s, trimmed at hover', \
     $others using 2:3 with points pt 6 ps 2.2 lc rgb 'black' title 'it\_robust\_from\_scratch, it\_robust (shipped); it\_aim and aim stage 3 lose every burst', \
     $others using 2:3:1 with labels offset 1.2,0.8 left noenhanced notitle, \
     $shipped using 2:3 with points pt 6 ps 2.2 lc rgb 'black' notitle, \
     $shipped using 2:3:1 with labels offset 0,-1.3 center noenhanced notitle
